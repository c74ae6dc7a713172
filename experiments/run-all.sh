#!/usr/bin/env bash
# `make experiments`: every experiment file here, run by maglev-experiment on real processes
# (lockstep unless MAGLEV_EXPERIMENT_MODE says realtime or paced), one DDS domain each; the
# reports and figures go to BUILD/experiments/NAME/, and BUILD/experiments/tables.md collects
# the tables. Fails when any run fails or any row is outside its tolerance.
set -uo pipefail
cd "$(dirname "$0")/.."
BUILD=${1:-build}
MODE=${MAGLEV_EXPERIMENT_MODE:-lockstep}
OUT="$BUILD/experiments"
mkdir -p "$OUT"
fastdds shm clean >/dev/null 2>&1 || true
: >"$OUT/tables.md"
domain=$(( ${MAGLEV_DDS_DOMAIN:-60} % 200 ))
failed=()
for file in experiments/[0-9]*.yaml; do
  name=$(basename "$file" .yaml)
  rm -rf "${OUT:?}/$name"
  printf '\033[1m[experiments]\033[0m %s (%s)\n' "$file" "$MODE"
  "$BUILD/bin/maglev-experiment" run "$file" --mode "$MODE" --out "$OUT/$name" --domain "$domain"
  rc=$?
  [ -f "$OUT/$name/report.md" ] && { cat "$OUT/$name/report.md"; echo; } >>"$OUT/tables.md"
  [ "$rc" = 0 ] || failed+=("$name (exit $rc)")
  domain=$((domain + 1))
done
printf '\033[1m[experiments]\033[0m tables: %s\n' "$OUT/tables.md"
if [ "${#failed[@]}" -gt 0 ]; then
  printf '\033[1m[experiments]\033[0m FAILED: %s\n' "${failed[@]}"
  exit 1
fi
printf '\033[1m[experiments]\033[0m all passed\n'
