#!/usr/bin/env bash
# Builds the libFuzzer targets of tests/fuzz with clang, ASan and UBSan in their own build
# directory and runs each in turn on a copy of its corpus; `make fuzz` calls this. See README.md.
#
#   tests/fuzz/run.sh [BUILD_DIR]      (default build-fuzz, or $FUZZ_BUILD_DIR)
#
# Environment:
#   FUZZ_SECONDS  run time of each target (default 600)
#   FUZZ_TARGETS  space-separated subset, e.g. "rig_yaml mcap_reader" (default: all)
#   FUZZ_JOBS     build parallelism (default 2)
#   FUZZ_MERGE=1  afterwards, add the inputs that found new coverage to the corpus in the tree
#                 (libFuzzer -merge=1: only those, so the tree corpus stays small)
#
# Exits non-zero if any target crashed, leaked, hung or ran out of memory; the reproducer is
# kept in BUILD_DIR/fuzz/artifacts/<target>/ and named in the output.
set -euo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
build="${1:-${FUZZ_BUILD_DIR:-build-fuzz}}"
case "$build" in /*) ;; *) build="$repo/$build" ;; esac
seconds="${FUZZ_SECONDS:-600}"
jobs="${FUZZ_JOBS:-2}"
all_targets=(rig_yaml controller_yaml scenario supervisor_config mcap_reader rig_frames)
read -r -a targets <<<"${FUZZ_TARGETS:-${all_targets[*]}}"

# clang and its runtime libraries (libFuzzer, ASan, UBSan live in libclang-rt-*-dev), plus the
# project's own build dependencies; only what is missing is installed.
"$repo/deploy/install-deps.sh"
missing=()
for p in clang libclang-rt-dev cmake; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  echo "fuzz: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

echo "fuzz: configuring $build (clang, -fsanitize=fuzzer,address,undefined)"
mkdir -p "$build"
cmake -S "$repo" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_COMPILER=clang \
  -DCMAKE_CXX_COMPILER=clang++ -DMAGLEV_FUZZ=ON >"$build/configure.log" 2>&1 || {
  cat "$build/configure.log" >&2
  exit 1
}
echo "fuzz: building ${targets[*]}"
build_targets=()
# The MCAP seeds are generated, not kept in git (CMakeLists.txt).
nice -n 10 cmake --build "$build" -j "$jobs" --target fuzz_seeds >>"$build/build.log" 2>&1 || {
  echo "fuzz: building the seeds failed; full log: $build/build.log" >&2
  exit 1
}
for t in "${targets[@]}"; do build_targets+=("fuzz_$t"); done
nice -n 10 cmake --build "$build" -j "$jobs" --target "${build_targets[@]}" >"$build/build.log" 2>&1 || {
  tail -n 50 "$build/build.log" >&2
  echo "fuzz: build failed; full log: $build/build.log" >&2
  exit 1
}

# Any sanitizer report is fatal and symbolised; UBSan stops at its first finding.
export ASAN_OPTIONS="${ASAN_OPTIONS:-abort_on_error=1:detect_leaks=1:symbolize=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}"

work="$build/fuzz"
summary="$work/summary.txt"
mkdir -p "$work"
rows=()
crashed=()
for t in "${targets[@]}"; do
  tree_corpus="$repo/tests/fuzz/corpus/$t"
  corpus="$work/corpus/$t"
  artifacts="$work/artifacts/$t"
  log="$work/$t.log"
  mkdir -p "$corpus" "$artifacts"
  # The working corpus grows over runs in the build dir; the tree's seeds are added each time.
  cp -n "$tree_corpus"/* "$corpus"/ 2>/dev/null || true
  cp -n "$build/fuzz-seeds/$t"/* "$corpus"/ 2>/dev/null || true
  before=$(find "$corpus" -type f | wc -l)
  artifacts_before=$(find "$artifacts" -type f | wc -l)
  dict=()
  [ -f "$repo/tests/fuzz/$t.dict" ] && dict=(-dict="$repo/tests/fuzz/$t.dict")
  echo "fuzz: $t for ${seconds} s (log: $log)"
  start=$(date +%s)
  set +e
  nice -n 10 "$build/bin/fuzz_$t" "$corpus" "${dict[@]}" -max_total_time="$seconds" \
    -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix="$artifacts/" \
    >"$log" 2>&1
  rc=$?
  set -e
  elapsed=$(($(date +%s) - start))
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  [ -n "$execs" ] || execs=$(grep -o '^#[0-9]*' "$log" | tail -1 | tr -d '#')
  [ -n "$execs" ] || execs=0
  after=$(find "$corpus" -type f | wc -l)
  new_artifacts=$(($(find "$artifacts" -type f | wc -l) - artifacts_before))
  crashes=$new_artifacts
  if [ "$rc" -ne 0 ] && [ "$crashes" -eq 0 ]; then crashes=1; fi
  if [ "$crashes" -gt 0 ]; then
    crashed+=("$t")
    echo "fuzz: CRASH in $t (exit $rc); last lines of $log:" >&2
    tail -n 25 "$log" >&2
    find "$artifacts" -type f -newermt "@$start" | while read -r f; do
      echo "fuzz: reproducer: $f" >&2
      echo "fuzz:   reproduce: $build/bin/fuzz_$t $f" >&2
    done
  fi
  if [ "${FUZZ_MERGE:-0}" = 1 ] && [ "$crashes" -eq 0 ]; then
    nice -n 10 "$build/bin/fuzz_$t" -merge=1 "$tree_corpus" "$corpus" >"$work/$t.merge.log" 2>&1
  fi
  rows+=("$t $elapsed $execs $((execs / (elapsed > 0 ? elapsed : 1))) $before $after $crashes")
done

{
  printf '%-18s %8s %12s %8s %13s %12s %8s\n' target seconds executions exec/s \
    corpus_before corpus_after crashes
  for r in "${rows[@]}"; do
    # shellcheck disable=SC2086
    printf '%-18s %8s %12s %8s %13s %12s %8s\n' $r
  done
} | tee "$summary"

if [ ${#crashed[@]} -gt 0 ]; then
  echo "fuzz: FAILED: ${crashed[*]} crashed; reproducers in $work/artifacts/ (see above)" >&2
  exit 1
fi
echo "fuzz: no crashes"
