#!/bin/bash
# A short device call: CUDA parity on this commit first, then the benches, then the kgd full rate.
set -u
G=$PWD/gpu; export LD_LIBRARY_PATH=$G/lib; cd $G
T0=$(date +%s); el() { echo "[$(( $(date +%s) - T0 )) s] $*" >> $OUT/times.txt; }
nvidia-smi --query-gpu=name,memory.total,clocks.max.sm --format=csv > $OUT/times.txt 2>&1; nproc >> $OUT/times.txt; cat commit.txt >> $OUT/times.txt
P=parity
timeout 120 bin/test_backends > $OUT/backends.log 2>&1; el "backends rc=$?"
HFDEM_PARITY_MODELS=$P/flemisch-2b.h5,$P/mixed-complex.h5,$P/terzaghi.h5,$P/kgd.h5,$P/brazilian.h5,$P/kgd-toughness.h5 \
  timeout 100 bin/test_backends --gtest_filter='*OnModelFiles' > $OUT/parity.log 2>&1; el "parity rc=$?"
{ timeout 60 bin/hfdem-bench-mech --backend cuda --steps 200 --sizes 1e4,1e5,1e6
  echo; timeout 30 bin/hfdem-bench-pore --backend cuda --sizes 1e4,1e5,1e6 --steps 500
  echo; timeout 30 bin/hfdem-bench-fracture --dormant 17000; } > $OUT/bench.md 2>&1; el bench
timeout 30 bin/hfdem-solve $P/kgd-full.h5 -o /tmp/kgd.h5 --backend cuda --no-progress --max-steps 40000 > $OUT/kgd.log 2>&1; el "kgd rc=$?"
(cd /tmp && python3 -c "
import h5py
f=h5py.File('kgd.h5','r'); print({k:v for k,v in f['summary'].attrs.items()})" >> $OUT/kgd.log 2>&1)
el done
