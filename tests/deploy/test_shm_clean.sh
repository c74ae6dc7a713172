#!/usr/bin/env bash
# deploy/shm-clean.sh removes Fast DDS files and loop channels no process uses, and keeps the
# ones in use (held open by a live process) and everything that is neither.
set -u
script=$1
dir=$(mktemp -d)
trap 'kill $holder 2>/dev/null; rm -rf "$dir"' EXIT
touch "$dir/fastrtps_port7400" "$dir/sem.fastrtps_port7400_mutex" "$dir/fast_datasharing_01.0f_0.0.1.3" \
  "$dir/fast_datasharing_in_use" "$dir/someone_elses_segment" "$dir/maglev-loop.d7.ball"
# A live process holding one of them open, as a participant holds its segments.
bash -c 'exec 3<"$1"; sleep 60' _ "$dir/fast_datasharing_in_use" &
holder=$!
sleep 0.3
out=$("$script" "$dir")
echo "$out"
fail=0
for gone in fastrtps_port7400 sem.fastrtps_port7400_mutex fast_datasharing_01.0f_0.0.1.3 maglev-loop.d7.ball; do
  [ -e "$dir/$gone" ] && { echo "FAIL: stale $gone was kept"; fail=1; }
done
for kept in fast_datasharing_in_use someone_elses_segment; do
  [ -e "$dir/$kept" ] || { echo "FAIL: $kept was removed"; fail=1; }
done
grep -q "4 stale Fast DDS / loop channel file(s) removed, 1 in use kept" <<<"$out" || { echo "FAIL: report"; fail=1; }
exit $fail
