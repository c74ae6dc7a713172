#!/usr/bin/env bash
# The fault matrix, long form (issue "fault isolation"): every case of
# tests/integration/test_fault_matrix.cpp in lockstep and in paced mode, with the machine under
# 2 x 100 % CPU load (two busy loops), the SIGKILL cases FAULT_SIGKILL_REPEATS times (default 30)
# and the others FAULT_REPEATS times (default 3). Each run is a process of its own (its own DDS
# domain and temp directory, and a crash or hang costs one run, not the rest); runs go round-robin
# over the cases, so a run stopped early has covered every case about equally.
# Prints progress (run n of N, ETA), then a Markdown table: fault x mode -> outcome, passed/total,
# wall time. Exits 1 on any failure (the failing runs' logs are kept), 3 if stopped before the end.
#
#   tests/faults/run.sh [BUILD_DIR]
#   FAULT_REPEATS=N FAULT_SIGKILL_REPEATS=N   repetitions
#   FAULT_FILTER=REGEX                        only the cases whose full gtest name matches
#   FAULT_STOP_AT=TIME                        start no run that would end after TIME (date -d)
#   FAULT_LOG_DIR=DIR                         where logs and the table go (default: a new /tmp dir)
set -uo pipefail

build=${1:-build}
bin="$build/bin/test_fault_matrix"
repeats=${FAULT_REPEATS:-3}
sigkill_repeats=${FAULT_SIGKILL_REPEATS:-30}
filter=${FAULT_FILTER:-.}
run_timeout_s=300
here=$(cd "$(dirname "$0")" && pwd)
source_dir=$(cd "$here/../.." && pwd)
log_dir=${FAULT_LOG_DIR:-$(mktemp -d /tmp/maglev-faults-XXXXXX)}
mkdir -p "$log_dir"
stop_at=0
if [ -n "${FAULT_STOP_AT:-}" ]; then stop_at=$(date -d "$FAULT_STOP_AT" +%s) || exit 2; fi

if [ ! -x "$bin" ]; then
  echo "faults: $bin not found; build it first (make build)" >&2
  exit 2
fi

# ---- load, and cleaning up after ourselves on every way out -------------------------------
burners=()
test_pid=""
kill_tree() {  # a process and all its descendants (the rig's processes run in groups of their own)
  local child
  for child in $(ps -o pid= --ppid "$1" 2>/dev/null); do kill_tree "$child"; done
  kill -KILL "$1" 2>/dev/null
}
cleanup() {
  if [ -n "$test_pid" ]; then kill_tree "$test_pid"; wait "$test_pid" 2>/dev/null; test_pid=""; fi
  for b in "${burners[@]}"; do kill "$b" 2>/dev/null; done
  burners=()
}
trap cleanup EXIT
trap 'echo; echo "faults: interrupted"; interrupted=1' INT TERM
interrupted=0
for _ in 1 2; do
  (while :; do :; done) &
  burners+=($!)
done

# ---- the cases ----------------------------------------------------------------------------
mapfile -t cases < <("$bin" --gtest_list_tests | awk '
  /^[^ ]/ { suite = $1; next }
  { print suite $1 }' | grep -E -- "$filter")
if [ "${#cases[@]}" -eq 0 ]; then
  echo "faults: no case matches '$filter'" >&2
  exit 2
fi

# What each case asserts, for the table (the tests' names say the same in camel case).
declare -A fault outcome
describe() { fault[$1]=$2; outcome[$1]=$3; }
describe SigkillOfTheActiveControllerHoldsThenLandsAndTripsNamingIt "SIGKILL active controller" \
  "holds hold_ticks−1, guard lands in time, trip *controller lost (servo)*, recording complete"
describe SigkillOfTheStandbyControllerLeavesTheBallFlyingWithoutATrip "SIGKILL standby controller" \
  "flies on under servo, no trip, activating pd refused, recording complete"
describe SigkillOfTheSupervisorLandsTheBallAndLeavesARecoverableRecording "SIGKILL supervisor" \
  "guard lands on the lost heartbeat, controllers up, \`recover\`: every seq, ≤ 100 ms lost"
describe SigkillOfTheSupervisorIsRecordedThroughTheLandingByTheRecorderProcess \
  "SIGKILL supervisor, recorder process" \
  "guard lands; maglev-recorder records on: every seq through the landing, footer, no \`recover\`"
describe SigkillOfTheRecorderProcessWithRecordingRequiredTripsAndLands \
  "SIGKILL recorder process (recording_required)" \
  "trip *recording failed (recorder)* after 1 s, supervisor lands it, \`recover\`: every seq"
describe SigkillOfThePlantTripsPlantStaleAndEveryOtherProcessStaysUp "SIGKILL plant" \
  "trip *plant stale (plant)*, supervisor and controllers up, recording complete"
describe ShortSigstopOfTheActiveControllerIsRiddenOut "SIGSTOP active 0.3 s" \
  "flies on, no trip, recording complete"
describe LongSigstopOfTheActiveControllerTripsNamingItAndLands "SIGSTOP active 5 s" \
  "holds hold_ticks−1, guard lands, trip *controller lost (servo)*, stays off after SIGCONT"
describe ShortSigstopOfTheStandbyControllerIsRiddenOut "SIGSTOP standby 0.3 s" \
  "flies on, no trip, recording complete"
describe LongSigstopOfTheStandbyControllerTripsNothingAndItIsUsableAgain "SIGSTOP standby 5 s" \
  "flies on, no trip; after SIGCONT \`activate pd\` accepted and flies"
describe ShortSigstopOfTheSupervisorIsRiddenOut "SIGSTOP supervisor 0.3 s" \
  "flies on, no trip, recording complete"
describe LongSigstopOfTheSupervisorLandsTheBallUnderTheGuard "SIGSTOP supervisor 5 s" \
  "guard lands on the lost heartbeat, trip *supervisor stalled (supervisor)*, stays off after SIGCONT"
describe AControllerRestartedUnderTheIdOfAStoppedOneArmsAndLevitates "restart under a stopped id" \
  "old one lost: guard lands, trip (servo); reset, the new one arms and flies; old killed"
describe StaleSharedMemoryOfAKilledRunNeitherStopsTheNextRunNorSurvivesShmClean "stale /dev/shm" \
  "a fresh run on the same domain levitates; shm-clean removes the stale files, flies on"
describe ASecondControllerWithAnIdInUseIsRefusedNamingBothAndTheFirstKept "second controller, id in use" \
  "it exits 4 naming the holder, event *duplicate controller* names both, first flies on, no trip"
describe AStoppedControllerReplacedUnderItsIdYieldsWhenItResumes "stopped standby replaced, resumed" \
  "new one announced; old one answers nothing, exits 4 naming it; \`activate pd\` flies the new one"

test_of() { local t=${1#*.}; echo "${t%/*}"; }  # Modes/FaultMatrix.Name/mode -> Name
mode_of() { echo "${1##*/}"; }
count_of() { case $(test_of "$1") in Sigkill*) echo "$sigkill_repeats" ;; *) echo "$repeats" ;; esac; }

# Round-robin schedule: repetition r of every case before repetition r+1 of any.
schedule=()
max=$((sigkill_repeats > repeats ? sigkill_repeats : repeats))
for ((r = 1; r <= max; r++)); do
  for c in "${cases[@]}"; do
    [ "$r" -le "$(count_of "$c")" ] && schedule+=("$c")
  done
done
total=${#schedule[@]}

declare -A passed ran failed_notes sum_ms max_ms
for c in "${cases[@]}"; do passed[$c]=0; ran[$c]=0; sum_ms[$c]=0; max_ms[$c]=0; failed_notes[$c]=""; done

estimate_ms() {  # of one run of case $1: its mean so far, else the mean of all runs, else 20 s
  local c=$1
  if [ "${ran[$c]}" -gt 0 ]; then echo $((sum_ms[$c] / ran[$c])); return; fi
  local n=0 s=0 k
  for k in "${cases[@]}"; do n=$((n + ran[$k])); s=$((s + sum_ms[$k])); done
  if [ "$n" -gt 0 ]; then echo $((s / n)); else echo 20000; fi
}
secs() { awk -v ms="$1" 'BEGIN { printf "%.1f", ms / 1000 }'; }
fmt_s() { printf '%dm%02ds' $(($1 / 60)) $(($1 % 60)); }

echo "faults: ${#cases[@]} cases, $total runs (SIGKILL x$sigkill_repeats, others x$repeats), 2 CPU burners; logs in $log_dir"
start_s=$(date +%s)
failures=0
stopped_early=0
n=0
for c in "${schedule[@]}"; do
  [ "$interrupted" = 1 ] && { stopped_early=1; break; }
  n=$((n + 1))
  now=$(date +%s)
  est=$(estimate_ms "$c")
  if [ "$stop_at" -gt 0 ] && [ $((now + est / 1000)) -gt "$stop_at" ]; then
    echo "faults: stopping before run $n of $total: it would end after $(date -d "@$stop_at" +%H:%M:%S)"
    stopped_early=1
    break
  fi
  eta_ms=0
  for ((i = n - 1; i < total; i++)); do eta_ms=$((eta_ms + $(estimate_ms "${schedule[$i]}"))); done
  rep=$((ran[$c] + 1))
  printf '[%d/%d] %s %s, run %d of %d (elapsed %s, ETA %s) ... ' "$n" "$total" "$(test_of "$c")" \
    "$(mode_of "$c")" "$rep" "$(count_of "$c")" "$(fmt_s $((now - start_s)))" "$(fmt_s $((eta_ms / 1000)))"
  log="$log_dir/$(test_of "$c")-$(mode_of "$c")-$rep.log"
  t0=$(date +%s%N)
  MAGLEV_FAULTS_LONG=1 "$bin" --gtest_filter="$c" >"$log" 2>&1 &
  test_pid=$!
  # A hung run is killed with everything it started (timeout(1) would orphan the rig).
  timed_out=0
  while kill -0 "$test_pid" 2>/dev/null && [ "$interrupted" = 0 ]; do
    if [ $((($(date +%s%N) - t0) / 1000000000)) -ge "$run_timeout_s" ]; then
      timed_out=1
      kill_tree "$test_pid"
    fi
    sleep 0.1
  done
  if [ "$interrupted" = 1 ]; then stopped_early=1; cleanup; rm -f "$log"; echo "interrupted"; break; fi
  wait "$test_pid"
  rc=$?
  test_pid=""
  ms=$((($(date +%s%N) - t0) / 1000000))
  ran[$c]=$((ran[$c] + 1))
  sum_ms[$c]=$((sum_ms[$c] + ms))
  [ "$ms" -gt "${max_ms[$c]}" ] && max_ms[$c]=$ms
  if [ "$rc" -eq 0 ] && grep -q '^\[  PASSED  \] 1 test' "$log"; then
    passed[$c]=$((passed[$c] + 1))
    echo "ok ($(secs "$ms") s)"
    rm -f "$log"
  else
    failures=$((failures + 1))
    # The first assertion that failed, on one line, for the table.
    why=$(grep -m1 -A2 -E ': Failure$' "$log" | tail -n +2 | tr '\n' ' ' | cut -c1-160)
    [ "$timed_out" = 1 ] && why="hung: killed after $run_timeout_s s. $why"
    [ -z "$why" ] && why="exit $rc"
    failed_notes[$c]+="run $rep: $why<br>"
    echo "FAILED ($(secs "$ms") s, exit $rc): $log"
  fi
done
end_s=$(date +%s)

# ---- the table ----------------------------------------------------------------------------
table="$log_dir/table.md"
{
  echo "| fault | mode | asserted outcome | passed/total | wall time per run (mean / max) | failures |"
  echo "|---|---|---|---|---|---|"
  for c in "${cases[@]}"; do
    t=$(test_of "$c")
    mean="–"
    [ "${ran[$c]}" -gt 0 ] && mean="$(secs $((sum_ms[$c] / ran[$c]))) s / $(secs "${max_ms[$c]}") s"
    echo "| ${fault[$t]:-$t} | $(mode_of "$c") | ${outcome[$t]:-} | ${passed[$c]}/${ran[$c]} | $mean | ${failed_notes[$c]:-} |"
  done
} >"$table"
echo
echo "faults: $n of $total runs started, $failures failed, $(fmt_s $((end_s - start_s))) under 2 CPU burners ($(nproc) CPUs)"
cat "$table"
echo
echo "table: $table"

cleanup
# Hundreds of SIGKILLed processes leave their Fast DDS files behind; remove what no process uses.
bash "$source_dir/deploy/shm-clean.sh"

if [ "$failures" -gt 0 ]; then
  echo "faults: FAILED; the failing runs' logs are in $log_dir"
  exit 1
fi
[ "$stopped_early" = 1 ] && exit 3
exit 0
