#!/usr/bin/env bash
# Runs the libFuzzer targets of the loaders (tests/fuzz/fuzz_*.cpp).
#
#   tests/fuzz/run.sh TARGET|all SECONDS [BUILD_DIR]
#
# Configures a clang build with -fsanitize=fuzzer-no-link,address,undefined in BUILD_DIR
# (default: $AUVDX_FUZZ_BUILD, else /tmp/auvdx-fuzz-build), builds fuzz_TARGET (or every
# target) and runs each for SECONDS seconds, one after the other, at nice 10. Each run starts
# from the seed corpus tests/fuzz/corpus/TARGET/ and the saved findings; inputs it adds to
# the corpus stay in BUILD_DIR/fuzz-corpus/TARGET/ (the seeds in the repository are not
# touched). A crash, sanitizer report, uncaught exception, timeout (> 5 s per input) or
# out-of-memory input is written to tests/fuzz/findings/TARGET/ — commit it with its fix:
# the ctest fuzz_replay_TARGET replays every file there. Logs: BUILD_DIR/fuzz-logs/TARGET.log.
# Prints one line per target: executions, seconds, new findings.
#
# Environment: JOBS (build parallelism, default 2), FUZZ_ARGS (extra libFuzzer flags, e.g.
# "-fork=1 -ignore_crashes=1" to go on after a crash), NO_BUILD=1 (use BUILD_DIR as it is,
# e.g. for two runs at once on one build).
set -euo pipefail

if [[ $# -lt 2 || $# -gt 3 ]]; then
  echo "usage: $0 TARGET|all SECONDS [BUILD_DIR]" >&2
  exit 2
fi
target=$1
seconds=$2
if ! [[ $seconds =~ ^[0-9]+$ ]] || [[ $seconds -lt 1 ]]; then
  echo "$0: SECONDS must be a positive whole number, got '$seconds'" >&2
  exit 2
fi
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
root=$(cd "$here/../.." && pwd)
build=${3:-${AUVDX_FUZZ_BUILD:-/tmp/auvdx-fuzz-build}}
jobs=${JOBS:-2}

all_targets=()
for f in "$here"/fuzz_*.cpp; do
  n=$(basename "$f" .cpp)
  all_targets+=("${n#fuzz_}")
done
if [[ $target == all ]]; then
  targets=("${all_targets[@]}")
else
  if [[ ! -f $here/fuzz_$target.cpp ]]; then
    echo "$0: unknown target '$target'; allowed: all ${all_targets[*]}" >&2
    exit 2
  fi
  targets=("$target")
fi

if [[ ${NO_BUILD:-0} != 1 ]]; then
command -v clang++ >/dev/null || { echo "$0: clang++ not found (Debian: apt-get install clang)" >&2; exit 1; }
launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
# EIGEN_MAX_STATIC_ALIGN_BYTES=0: clang 14 refuses Eigen's alignas(16) on fixed-size matrices
# whose scalar is a 32-byte lane register (core/src/batch.cpp: "requested alignment is less
# than minimum alignment of 32"); g++ accepts it. The fuzzed parsers do not depend on it.
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
  "${launcher[@]}" -DAUVDX_FUZZ=ON -DAUVDX_BUILD_BENCHMARKS=OFF \
  "-DCMAKE_CXX_FLAGS=-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -DEIGEN_MAX_STATIC_ALIGN_BYTES=0" \
  >"$build.configure.log" 2>&1 || { cat "$build.configure.log" >&2; exit 1; }
fi

# A target whose parser is not declared yet (see tests/fuzz/CMakeLists.txt) is not built.
available=$(cmake --build "$build" --target help 2>/dev/null | sed -n 's/^\.\.\. \(fuzz_[a-z_]*\)$/\1/p')
built=()
for t in "${targets[@]}"; do
  if grep -qx "fuzz_$t" <<<"$available"; then
    built+=("$t")
  else
    echo "$0: fuzz_$t is not configured (its parser is not declared); skipped" >&2
  fi
done
[[ ${#built[@]} -gt 0 ]] || exit 1
if [[ ${NO_BUILD:-0} != 1 ]]; then
  cmake --build "$build" -j"$jobs" --target "${built[@]/#/fuzz_}"
fi

mkdir -p "$build/fuzz-logs"
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
status=0
summary=()
for t in "${built[@]}"; do
  work="$build/fuzz-corpus/$t"
  findings="$here/findings/$t"
  mkdir -p "$work" "$findings"
  before=$(find "$findings" -type f | wc -l)
  dict=()
  [[ -f $here/dict/$t.dict ]] && dict=("-dict=$here/dict/$t.dict")
  log="$build/fuzz-logs/$t.log"
  echo "== fuzz_$t for ${seconds}s (log: $log)"
  rc=0
  # shellcheck disable=SC2086
  nice -n 10 "$build/tests/fuzz/fuzz_$t" -max_total_time="$seconds" -timeout=5 -rss_limit_mb=2048 \
    -print_final_stats=1 -artifact_prefix="$findings/" "${dict[@]}" ${FUZZ_ARGS:-} \
    "$work" "$here/corpus/$t" "$findings" >"$log" 2>&1 || rc=$?
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  secs=$(sed -n 's/^stat::.*//; s/^Done \([0-9]*\) runs in \([0-9]*\) second.*/\2/p' "$log" | tail -1)
  after=$(find "$findings" -type f | wc -l)
  new=$((after - before))
  line="fuzz_$t: ${execs:-?} executions, ${secs:-$seconds} s, exit $rc, new findings: $new"
  [[ $rc -ne 0 || $new -ne 0 ]] && { status=1; grep -m1 -A25 -E "ERROR: |runtime error|fuzz finding|terminate called|deadly signal" "$log" || tail -30 "$log"; }
  summary+=("$line")
done
printf '%s\n' "${summary[@]}"
exit $status
