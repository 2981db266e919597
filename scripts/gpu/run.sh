#!/bin/bash
# One device call: bench, kgd full rate, then the hf-nf h/2 batch and KGD grown without a path to 3 s
# (as far as the call's time allows) beside the parity tests. Writes under $OUT. BENCH=0: no bench and
# no kgd rate (a short call: LIMIT [s] below 450).
set -u
G=$PWD/gpu; export LD_LIBRARY_PATH=$G/lib; cd $G
T0=$(date +%s); el() { echo "[$(( $(date +%s) - T0 )) s] $*" >> $OUT/times.txt; }
nvidia-smi --query-gpu=name,memory.total,clocks.max.sm --format=csv > $OUT/times.txt 2>&1; nproc >> $OUT/times.txt; cat commit.txt >> $OUT/times.txt
tar xJf models.tar.xz && el untar
[ "${BENCH:-1}" = 1 ] && { bin/hfdem-bench-mech --backend cuda --steps 200 --sizes 1e4,1e5,1e6,4e6
  echo; echo "explicit:"; bin/hfdem-bench-mech --backend cuda --steps 200 --sizes 1e6 --intact explicit
  echo; bin/hfdem-bench-pore --backend cuda --sizes 1e4,1e5,1e6,4e6 --steps 500
  echo; bin/hfdem-bench-fracture --dormant 17000
  } > $OUT/bench.md 2>&1; el bench
P=parity
[ "${BENCH:-1}" = 1 ] && timeout 30 bin/hfdem-solve $P/kgd-full.h5 -o /tmp/kgd.h5 --backend cuda --no-progress --max-steps ${KGDSTEPS:-40000} > $OUT/kgd.log 2>&1; el "kgd rc=$?"
(cd /tmp && python3 -c "
import h5py
f=h5py.File('kgd.h5','r'); print({k:v for k,v in f['summary'].attrs.items()})" >> $OUT/kgd.log 2>&1)
mkdir -p /tmp/r
for m in models/*.h5; do n=$(basename $m .h5)
  left=$(( ${LIMIT:-585} - 35 - ($(date +%s) - T0) )); tl=${NFT:-230}; [ $tl -gt $left ] && tl=$left
  case $n in kgdany*) tl=$left;; esac  # the long one: what the call's LIMIT [s] leaves
  ( OMP_NUM_THREADS=1 timeout $tl bin/hfdem-solve $m -o /tmp/r/$n.h5 --backend cuda --no-progress > /tmp/r/$n.log 2>&1; echo "rc=$?" >> /tmp/r/$n.log
    f=/tmp/r/$n.h5; [ -f $f ] || f=/tmp/r/$n.h5.tmp; python3 reduce.py $f /tmp/r/$n-red.h5 >> /tmp/r/$n.log 2>&1 ) &
done
timeout 120 bin/test_backends > $OUT/backends.log 2>&1; el "backends rc=$?"
HFDEM_PARITY_MODELS=$P/flemisch-2b.h5,$P/mixed-complex.h5,$P/terzaghi.h5,$P/kgd.h5,$P/brazilian.h5,$P/kgd-toughness.h5 \
  timeout 100 bin/test_backends --gtest_filter='*OnModelFiles' > $OUT/parity.log 2>&1; el "parity rc=$?"
HFDEM_PARITY_MODELS=$P/hf-nf-90.h5 HFDEM_PARITY_STEPS=${NFSTEPS:-15000} timeout 60 bin/test_backends --gtest_filter='*OnModelFiles' >> $OUT/parity.log 2>&1; el "parity-nf rc=$?"
wait; el nf
cd /tmp/r && ls -la >> $OUT/times.txt && tar cf - $(ls *-red.h5 *.log | grep -v kgdany) | xz -1 -T8 > $OUT/nf.tar.xz
ls kgdany* >/dev/null 2>&1 && tar cf - kgdany* | xz -1 -T8 > $OUT/kgdany.tar.xz
el done
