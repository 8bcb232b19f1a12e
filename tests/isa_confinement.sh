#!/bin/sh
# usage: isa_confinement.sh OBJDUMP LIBRARY [wide]
# The default build must run on any x86-64 (SSE2): only the per-instruction-set code may use
# AVX (VEX/EVEX-encoded) instructions — in libauvdx_core.a the batch kernels batch_avx2,
# batch_avx512, functions of the AVX2/AVX-512 lane types (LaneIsa 1 and 2: right-hand sides)
# and the intrinsic helpers lanes_detail::avx2_* and lanes_detail::avx512_*
# (compare, blend, ceil); in libauvdx_tuning.a the gradient kernels vdual_kernel<N, LaneIsa 1
# or 2> — since they are called only on processors that have the set. Fails naming every
# other function that does. With "wide", also checks that some AVX2 and some AVX-512 function
# (LaneIsa 1, 2) really uses 4- and 8-double registers (ymm, zmm).
set -eu
objdump=$1
library=$2
wide=${3:-}
out=$(mktemp)
trap 'rm -f "$out"' EXIT
"$objdump" -d -C --no-show-raw-insn "$library" | awk '
  /^[0-9a-f]+ <.*>:$/ { name = substr($0, index($0, "<")); next }
  /\t(v[a-z0-9]+|k(mov|and|or|xor|not|test|shift|unpck|add)[a-z]*) / {
    avx[name] = 1
    if ($0 ~ /ymm/) ymm[name] = 1
    if ($0 ~ /zmm/) zmm[name] = 1
  }
  END {
    for (n in avx) print "avx\t" n
    for (n in ymm) print "ymm\t" n
    for (n in zmm) print "zmm\t" n
  }' > "$out"
allowed='batch_avx(2|512)\(|\(auvdx::LaneIsa\)[12]|lanes_detail::avx(2|512)_'
bad=$(grep '^avx' "$out" | cut -f2 | grep -Ev "$allowed" || true)
if [ -n "$bad" ]; then
  echo "AVX instructions outside the per-instruction-set batch functions of $library:"
  echo "$bad"
  exit 1
fi
n=$(grep -c '^avx' "$out" || true)
echo "AVX instructions in $n functions, all of them kernels for AVX2/AVX-512"
if [ "$wide" = wide ]; then
  grep '^ymm' "$out" | grep -q 'LaneIsa)1>' || { echo "no AVX2 kernel uses a ymm register"; exit 1; }
  grep '^zmm' "$out" | grep -q 'LaneIsa)2>' || { echo "no AVX-512 kernel uses a zmm register"; exit 1; }
  echo "the AVX2 and AVX-512 kernels use ymm and zmm registers"
fi
