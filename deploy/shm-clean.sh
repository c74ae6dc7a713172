#!/usr/bin/env bash
# Removes the Fast DDS files in /dev/shm that no live process maps: what killed participants
# leave behind; and the loop channels (maglev-loop.*) of plants that died (the next plant of the
# rig replaces its own anyway). `fastdds shm clean` removes only SHM-transport segments it can prove are zombies;
# data-sharing pools (fast_datasharing_*) and port files of killed processes stay, and a lab
# machine that runs many experiments collects hundreds of them (997 here after a day of tests).
# A file is kept if any process has it mapped (/proc/*/maps) or open (/proc/*/fd), so this is
# safe while other experiments run.
#   deploy/shm-clean.sh [--dry-run] [DIR (default /dev/shm)]
set -uo pipefail
dry=0
if [ "${1:-}" = "--dry-run" ]; then dry=1; shift; fi
dir=${1:-/dev/shm}
in_use=$(mktemp)
trap 'rm -f "$in_use"' EXIT
{
  cat /proc/[0-9]*/maps 2>/dev/null | awk '$6 ~ "^/" {print $6}'
  for fd in /proc/[0-9]*/fd/*; do readlink "$fd" 2>/dev/null; done
} | sort -u >"$in_use"
removed=0
kept=0
for f in "$dir"/fast_datasharing_* "$dir"/fastrtps_* "$dir"/sem.fast_datasharing_* "$dir"/sem.fastrtps_* \
  "$dir"/maglev-loop.*; do
  [ -e "$f" ] || continue
  if grep -qxF "$f" "$in_use" || grep -qxF "$f (deleted)" "$in_use"; then
    kept=$((kept + 1))
    continue
  fi
  if [ "$dry" = 1 ]; then echo "would remove $f"; else rm -f "$f"; fi
  removed=$((removed + 1))
done
echo "shm-clean: $removed stale Fast DDS / loop channel file(s) $([ "$dry" = 1 ] && echo "to remove" || echo removed), $kept in use kept ($dir)"
