#!/usr/bin/env bash
# `make demo`: the whole loop on one machine with the simulated ball of paper 000.
# Starts maglev-recorder, the supervisor, plant_server (realtime, or paced when a short trial of
# the DDS loop misses deadlines) and two controller_nodes (servo state feedback and PD); levitates, steps the
# reference by 0.5 mm, switches controller live, steps back, lands, stops everything and prints
# where the recording is and what it says.
# Ctrl-C at any point lands the ball and stops all processes.
set -uo pipefail
cd "$(dirname "$0")/.."
BUILD=${1:-build}
BIN="$BUILD/bin"
export MAGLEV_DDS_DOMAIN=${MAGLEV_DDS_DOMAIN:-7}
RIG=config/rigs/ball.yaml
LOGDIR=$(mktemp -d "${TMPDIR:-/tmp}/maglev-demo.XXXXXX")
PLANT_ARGS=${MAGLEV_PLANT_ARGS:-}            # e.g. "--sched-fifo --cpu 1 --spin-us 100"
CONTROLLER_ARGS=${MAGLEV_CONTROLLER_ARGS:-}  # e.g. "--sched-fifo"

say() { printf '\033[1m[demo]\033[0m %s\n' "$*"; }
# ctl, run (a command Ctrl-C can interrupt), pause, plant_seq, start, stop_processes
. deploy/procs.sh
# Waits for TICKS of plant time (10000 = 1 s), not wall time: a paced plant on a busy
# machine runs slower than the clock, and a step response needs its full second.
hold() {
  local start now target
  start=$(plant_seq); start=${start:-0}
  target=$((start + $1))
  for _ in $(seq 300); do
    now=$(plant_seq); now=${now:-0}
    [ "$now" -ge "$target" ] && return 0
    pause 0.2
  done
}

stopping=0
shutdown() {  # "interrupted": every process already got the terminal's SIGINT
  [ "$stopping" = 1 ] && return
  stopping=1
  local grace=0
  if [ "${1:-}" = interrupted ]; then
    # Each process reacts to that SIGINT itself: the plant's guard lands the ball, the
    # supervisor waits for the touchdown and closes the recording. A second SIGINT would
    # tell the plant to cut the drive at once, so give them time first.
    grace=150
  else
    say "landing and stopping"
    run ctl land >/dev/null 2>&1 && run ctl wait idle --timeout 10 >/dev/null 2>&1
  fi
  local rig=() p
  for p in "${PIDS[@]}"; do [ "$p" = "${RECORDER_PID:-}" ] || rig+=("$p"); done
  wait_exit "$grace" "${rig[@]}"
  stop_processes "${rig[@]}"
  # The recorder last: the file holds the landing and every process's last word, then closes.
  [ -n "${RECORDER_PID:-}" ] && stop_processes "$RECORDER_PID"
  wait 2>/dev/null
}
interrupted() {
  echo
  say "Ctrl-C: the plant's guard lands the ball, then everything stops"
  shutdown interrupted
  local recording
  recording=$(ls -1t recordings/*.mcap 2>/dev/null | head -1)
  [ -n "$recording" ] && say "recording (up to the interruption): $recording"
  exit 130
}
trap interrupted INT TERM

fastdds shm clean >/dev/null 2>&1 || true
deploy/shm-clean.sh >/dev/null 2>&1 || true
mkdir -p recordings

# Can this machine close the 10 kHz loop over DDS on time? Asked of the loop itself: the same
# processes on a scratch DDS domain, held ARMED for TRIAL_S seconds (both controllers answer
# every sample, nothing is driven), count the answers that were not in by the next tick. A raw
# UDP probe is not enough: the DDS loop misses many times more deadlines than UDP on a virtual
# machine. Realtime is chosen only with a wide margin under the supervisor's deadline-miss trip
# (1 % per window); otherwise the simulated plant runs `paced`: on the wall-clock schedule, but
# each tick waits for its command instead of missing it, so timing can never land the ball.
TRIAL_S=${MAGLEV_TRIAL_S:-2}
# 0.01 %, a hundredth of the trip's rate: the trip counts misses per 1000-tick window and the
# trial only their average. A trial of 0.088 % late answers (19 of 21,623) was followed at
# levitation by 19 misses in one window (1.9 %) and the trip: 2 of 20 fresh-clone demos failed at
# the former 0.1 % once the 100 us time slices made such trials common on this 2-vCPU guest.
REALTIME_MAX_LATE_PER_10K=1
loop_trial() {  # prints "ON_TIME LATE": the answers of an ARMED realtime run
  local dir domain=$(((MAGLEV_DDS_DOMAIN + 1) % 233)) tp=()
  dir=$(mktemp -d "$LOGDIR/trial.XXXXXX")
  MAGLEV_DDS_DOMAIN=$domain "$BIN/supervisor" run --config config/supervisor/ball.yaml \
    --recordings-dir "$dir" >"$dir/supervisor.log" 2>&1 & tp+=($!)
  MAGLEV_DDS_DOMAIN=$domain "$BIN/plant_server" --rig "$RIG" --mode realtime $PLANT_ARGS \
    >"$dir/plant_server.log" 2>&1 & tp+=($!)
  for c in ball_servo ball_pd; do
    MAGLEV_DDS_DOMAIN=$domain "$BIN/controller_node" --config config/controllers/$c.yaml \
      $CONTROLLER_ARGS >"$dir/$c.log" 2>&1 & tp+=($!)
  done
  local armed=0
  for _ in $(seq 50); do
    MAGLEV_DDS_DOMAIN=$domain ctl arm >/dev/null 2>&1 && { armed=1; break; }
    sleep 0.2
  done
  [ "$armed" = 1 ] && sleep "$TRIAL_S"
  kill -INT "${tp[1]}" "${tp[2]}" "${tp[3]}" 2>/dev/null
  wait "${tp[1]}" "${tp[2]}" "${tp[3]}" 2>/dev/null
  kill -INT "${tp[0]}" 2>/dev/null; wait "${tp[0]}" 2>/dev/null
  sed -n 's/.*over \([0-9]*\) answers (\([0-9]*\) late).*/\1 \2/p' "$dir/plant_server.log"
}
if [ -z "${MAGLEV_PLANT_MODE:-}" ]; then
  say "measuring the 10 kHz loop over DDS on this machine (${TRIAL_S} s ARMED, realtime)"
  read -r on_time late <<<"$(loop_trial)"
  late=${late:-0}; answers=$((${on_time:-0} + late))  # the plant counts on-time and late apart
  if [ "$answers" -gt 10000 ] && [ $((late * 10000)) -le $((answers * REALTIME_MAX_LATE_PER_10K)) ]; then
    MAGLEV_PLANT_MODE=realtime
    say "$late of $answers answers late ($(awk "BEGIN{printf \"%.3f\", 100*$late/$answers}") %, limit 0.01 %): running the plant 'realtime'"
  else
    MAGLEV_PLANT_MODE=paced
    if [ "$answers" -gt 0 ]; then
      say "$late of $answers answers late ($(awk "BEGIN{printf \"%.3f\", 100*$late/$answers}") %, realtime needs <= 0.01 %)"
    else
      say "the trial loop did not run (logs in $LOGDIR/trial.*)"
    fi
    say "running the plant 'paced': each tick waits for its command (MAGLEV_PLANT_MODE=realtime to insist)"
  fi
fi
before=$(ls -1 recordings/*.mcap 2>/dev/null | wc -l)

SUPERVISOR_CONFIG=${MAGLEV_SUPERVISOR_CONFIG:-config/supervisor/ball.yaml}
# The recorder is a process of its own, in a session of its own so a Ctrl-C in the terminal does
# not reach it: what the rig does after a supervisor crash or a Ctrl-C is recorded as well, and
# shutdown stops it last.
start recorder setsid "$BIN/maglev-recorder" --config "$SUPERVISOR_CONFIG"
RECORDER_PID=${PIDS[-1]}
start supervisor "$BIN/supervisor" run --config "$SUPERVISOR_CONFIG" --recorder process
# Tick 0 waits for both plant/trace readers (recorder and supervisor): the file starts at seq 0.
start plant_server "$BIN/plant_server" --rig "$RIG" --mode ${MAGLEV_PLANT_MODE:-realtime} \
  --trace-readers 2 $PLANT_ARGS
start servo "$BIN/controller_node" --config config/controllers/ball_servo.yaml $CONTROLLER_ARGS
start pd "$BIN/controller_node" --config config/controllers/ball_pd.yaml $CONTROLLER_ARGS
# The dashboard: live plots and controls in a browser, and this machine's recordings for review.
# Port 8090 (MAGLEV_GATEWAY_PORT), loopback only; its tokens are new for every demo.
start_gateway "${MAGLEV_GATEWAY_PORT:-8090}"

step() {  # description, command...
  local what=$1; shift
  say "$what"
  if ! run "$@"; then
    [ "$stopping" = 1 ] && exit 130
    say "FAILED: $what (logs in $LOGDIR)"; shutdown; exit 1
  fi
}

# Arming waits for the plant and both controllers to be discovered and tracking.
arm_when_ready
step "armed: controllers compute in shadow" ctl status
step "levitate under servo state feedback (poles -50±30j, -60)" ctl levitate
step "waiting for levitation" ctl wait levitating --timeout 10
hold 15000
step "reference step +0.5 mm (1.6 -> 2.1 mm)" ctl step 0.0005
hold 10000
step "live switch to the PD controller" ctl activate pd
hold 10000
step "reference step back -0.5 mm under PD" ctl step 0
hold 10000
step "land" ctl land
step "waiting for touchdown" ctl wait idle --timeout 10
if [ -t 0 ] && [ -t 1 ] && [ -n "${GATEWAY_URL:-}" ]; then
  # At a terminal the rig stays up: the recording can be reviewed and the ball flown again from
  # the dashboard before everything stops.
  say "the dashboard stays up: $GATEWAY_URL (Review shows this run); press Enter to stop"
  read -r _ || true
fi
shutdown
trap - INT TERM

recording=$(ls -1t recordings/*.mcap 2>/dev/null | head -1)
if [ -z "$recording" ] || [ "$(ls -1 recordings/*.mcap | wc -l)" -le "$before" ]; then
  say "no recording was written (see $LOGDIR/recorder.log)"
  exit 1
fi
say "recording: $recording"
"$BIN/maglev-review" summary "$recording"
"$BIN/maglev-review" plot "$recording" -o "${recording%.mcap}.svg" >/dev/null && say "plot: ${recording%.mcap}.svg"
grep -h "stopped after" "$LOGDIR/plant_server.log" | sed 's/^/[plant] /'
