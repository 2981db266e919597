#!/bin/bash
# Builds the git-ignored gpu/ folder for a device machine without the Debian libraries
# (docs/performance.md, "Running the GPU checks"): the CUDA binaries of build/ (run `make build` first),
# the shared libraries they need, parity models, the hf-nf h/2 models, and the call scripts of
# scripts/gpu/. On the device: `bash gpu/run.sh` (bench, kgd rate, hf-nf h/2 batch, parity) or
# `bash gpu/parity.sh` (parity only); both write under $OUT. Keep gpu/ under 64 MiB.
set -euo pipefail
cd "$(dirname "$0")/.."
B=build/bin
for t in hfdem-mesh hfdem-solve test_backends hfdem-bench-mech hfdem-bench-pore hfdem-bench-fracture; do
  [ -x $B/$t ] || { echo "gpu-bundle: $B/$t not found: run make build" >&2; exit 1; }
done
$B/hfdem-solve --version | grep -q cuda || { echo "gpu-bundle: $B/hfdem-solve has no CUDA backend (nvcc not found at build)" >&2; exit 1; }
rm -rf gpu.tmp && mkdir -p gpu.tmp/bin gpu.tmp/lib gpu.tmp/parity gpu.tmp/models
cp $B/{hfdem-solve,test_backends,hfdem-bench-mech,hfdem-bench-pore,hfdem-bench-fracture} gpu.tmp/bin/ && strip gpu.tmp/bin/*
for b in gpu.tmp/bin/*; do ldd $b | awk '/=>/ {print $3}'; done | sort -u \
  | grep -vE 'libc\.so|libm\.so|libstdc\+\+|libgcc_s|ld-linux|libcuda\.so|libresolv' | xargs -I{} cp -L {} gpu.tmp/lib/
for c in flemisch-2b mixed-complex terzaghi kgd brazilian kgd-toughness hf-nf-90; do
  $B/hfdem-mesh cases/$c/scene.toml -o gpu.tmp/parity/$c.h5 --quiet
done
$B/hfdem-mesh cases/kgd/full.toml -o gpu.tmp/parity/kgd-full.h5 --quiet
h2=(--set 'mesh.refine[0].size=0.005' --set 'mesh.refine[1].size=0.0025')
for c in 30 60 90; do $B/hfdem-mesh cases/hf-nf-$c/scene.toml -o gpu.tmp/models/nf$c-h2.5.h5 --quiet "${h2[@]}"; done
for sy in 2 4 6 8; do
  $B/hfdem-mesh cases/hf-nf-stress/scene.toml -o gpu.tmp/models/st$sy-h2.5.h5 --quiet "${h2[@]}" --set in_situ_stress.y=${sy}e6
done
# KGD grown without a path (issue: from 1 s on), to 3 s or as far as the call allows
$B/hfdem-mesh cases/kgd/anywhere.toml -o gpu.tmp/models/kgdany-3s.h5 --quiet --set time.end=3.0 --set time.output_interval=0.1
(cd gpu.tmp && tar cf - models | xz -6 -T2 > models.tar.xz && rm -rf models)
cp scripts/gpu/{run.sh,parity.sh,short.sh,reduce.py} gpu.tmp/  # attach_model.py runs here, on what comes back
git log -1 --format=%h > gpu.tmp/commit.txt
rm -rf gpu && mv gpu.tmp gpu
echo "gpu-bundle: gpu/ $(du -sh gpu | cut -f1) for commit $(cat gpu/commit.txt)"
