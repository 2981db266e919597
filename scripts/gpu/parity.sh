#!/bin/bash
# Short device call: CUDA parity of the final commit only.
set -u
G=$PWD/gpu; export LD_LIBRARY_PATH=$G/lib; cd $G
T0=$(date +%s); el() { echo "[$(( $(date +%s) - T0 )) s] $*" >> $OUT/times.txt; }
nvidia-smi --query-gpu=name --format=csv > $OUT/times.txt 2>&1; cat commit.txt >> $OUT/times.txt
timeout 110 bin/test_backends > $OUT/backends.log 2>&1; el "backends rc=$?"
P=parity; HFDEM_PARITY_MODELS=$P/flemisch-2b.h5,$P/mixed-complex.h5,$P/terzaghi.h5,$P/kgd.h5,$P/hf-nf-90.h5 \
  timeout 80 bin/test_backends --gtest_filter='*OnModelFiles' > $OUT/parity.log 2>&1; el "parity rc=$?"
