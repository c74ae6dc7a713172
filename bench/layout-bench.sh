#!/usr/bin/env bash
# Paper 003's layout study (issue 16): one evaluation of the superposed objective next to a
# direct FDM solve of the same layout (layout_objective_bench, same run), then the whole study
# (7 weightings x 9 gaps x 10 runs x 300 generations x 32) on all cores, its wall time, and the
# machine's load before and after (timings are only comparable on a quiet machine).
# Usage: bench/layout-bench.sh [build dir (build)] [threads (all cores)]
set -euo pipefail
build=${1:-build}
threads=${2:-$(nproc)}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
echo "== load before: $(uptime)"
"$build/bin/layout_objective_bench" --benchmark_min_time=0.3 --benchmark_color=false
echo "== the whole study on $threads threads"
start=$(date +%s%N)
"$build/bin/maglev-layout" study --quiet --threads "$threads" --out "$out" | grep -E "^Timing|^J_Z0"
end=$(date +%s%N)
ms=$(( (end - start) / 1000000 ))
echo "whole study wall time (process): $((ms / 1000)).$(printf %03d $((ms % 1000))) s (goal: <= 180 s on 2 cores)"
echo "== load after: $(uptime)"
