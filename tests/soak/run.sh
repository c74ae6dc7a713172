#!/usr/bin/env bash
# `make soak`: the ball levitating for SOAK_SECONDS (1800) of wall time in lockstep under a noisy
# scenario, the active controller switched servo <-> pd every SOAK_SWITCH_S (10) s; every
# process's resident memory sampled every SOAK_SAMPLE_S (10) s. At the end: the recording read
# back (samples, gaps, lost, switches, trips) and the memory slope of each process after a
# warm-up, as one table (tests/soak/README.md). Exits 1 on any failed criterion, 130 on Ctrl-C;
# the figures are printed either way.
#   tests/soak/run.sh [BUILD_DIR (build)]
set -euo pipefail
cd "$(dirname "$0")/../.."
BUILD=${1:-build}
BIN="$BUILD/bin"
SOAK_SECONDS=${SOAK_SECONDS:-1800}
SOAK_SWITCH_S=${SOAK_SWITCH_S:-10}
SOAK_SAMPLE_S=${SOAK_SAMPLE_S:-10}
SOAK_PROGRESS_S=${SOAK_PROGRESS_S:-60}
SOAK_WARMUP_S=${SOAK_WARMUP_S:-120}
SOAK_MAX_SLOPE_KIB_H=${SOAK_MAX_SLOPE_KIB_H:-1024}
SOAK_SCENARIO=${SOAK_SCENARIO:-tests/soak/ball_noise.yaml}
# Its own domain, away from the demo (7), the benchmarks (9, 10) and the integration tests
# (150-229), so a soak can run next to any of them.
export MAGLEV_DDS_DOMAIN=${SOAK_DOMAIN:-$((60 + $$ % 80))}
OUT=${SOAK_OUT:-$BUILD/soak/$(date -u +%Y%m%dT%H%M%SZ)}
LOGDIR=$(mktemp -d "${TMPDIR:-/tmp}/maglev-soak.XXXXXX")
RSS_CSV="$LOGDIR/rss.csv"

say() { printf '[soak %s] %s\n' "$(date -u +%H:%M:%S)" "$*"; }
# shellcheck source-path=SCRIPTDIR/../..
# shellcheck source=deploy/procs.sh
. deploy/procs.sh

# Whatever ends the script (the end of the run, an error, Ctrl-C), no child outlives it and the
# work directory goes; what it holds is in OUT by then.
# shellcheck disable=SC2317  # reached through the trap
cleanup() {
  local alive=() p
  for p in "${PIDS[@]}"; do kill -0 "$p" 2>/dev/null && alive+=("$p"); done
  if [ ${#alive[@]} -gt 0 ]; then stop_processes "${alive[@]}" || true; fi
  wait 2>/dev/null || true
  mkdir -p "$OUT"
  cp -p "$LOGDIR"/*.log "$LOGDIR"/*.csv "$OUT"/ 2>/dev/null || true
  rm -rf "$LOGDIR"
}
trap cleanup EXIT
# A terminal's Ctrl-C reaches every child too: the plant's guard lands the ball and the
# supervisor closes the recording by themselves. A SIGTERM reaches only this script, so it
# passes that same SIGINT on. The loop below notices the flag and goes on to the report with
# what was recorded.
interrupted=0
trap 'interrupted=1' INT
trap 'interrupted=1; kill -INT "${PIDS[@]}" 2>/dev/null || true' TERM

# The binaries are pinned for the whole run: a rebuild of BUILD_DIR during it replaces them
# (the linker unlinks and writes anew), and a `ctl` or a review at minute 30 must be the same
# build as the processes it talks to. A hard link keeps the old file; a copy where none can be.
mkdir "$LOGDIR/bin"
for b in supervisor plant_server controller_node maglev-review; do
  ln "$BIN/$b" "$LOGDIR/bin/$b" 2>/dev/null || cp "$BIN/$b" "$LOGDIR/bin/$b" 2>/dev/null || true
  "$LOGDIR/bin/$b" --help >/dev/null 2>&1 || { say "no working $BIN/$b (being rebuilt? make build)"; exit 1; }
done
BIN="$LOGDIR/bin"
fastdds shm clean >/dev/null 2>&1 || true
deploy/shm-clean.sh >/dev/null 2>&1 || true
mkdir -p "$OUT"
say "DDS domain $MAGLEV_DDS_DOMAIN, work dir $LOGDIR, output $OUT"
say "${SOAK_SECONDS} s levitating, a switch every ${SOAK_SWITCH_S} s, scenario $SOAK_SCENARIO"

start supervisor "$BIN/supervisor" run --config config/supervisor/ball.yaml --recordings-dir "$LOGDIR"
start plant_server "$BIN/plant_server" --rig config/rigs/ball.yaml --mode lockstep --scenario "$SOAK_SCENARIO"
start servo "$BIN/controller_node" --config config/controllers/ball_servo.yaml
start pd "$BIN/controller_node" --config config/controllers/ball_pd.yaml

failures=()
fail() { failures+=("$*"); say "FAIL: $*"; }

# Died means exited before the end phase asked it to: the only way a process leaves early.
dead_process() {
  local i
  for i in "${!PIDS[@]}"; do
    kill -0 "${PIDS[$i]}" 2>/dev/null || { echo "${NAMES[$i]}"; return 0; }
  done
  return 1
}

T0=$EPOCHREALTIME
elapsed() { awk -v a="$T0" -v b="$EPOCHREALTIME" 'BEGIN{printf "%.1f", b - a}'; }
echo "elapsed_s,process,pid,vm_rss_kib,rss_anon_kib" >"$RSS_CSV"
declare -A last_rss
sample_rss() {
  local t i pid vals
  t=$(elapsed)
  for i in "${!PIDS[@]}"; do
    pid=${PIDS[$i]}
    vals=$(awk '/^VmRSS:/{r=$2} /^RssAnon:/{a=$2} END{if (r != "") print r "," a}' \
      "/proc/$pid/status" 2>/dev/null) || continue
    [ -n "$vals" ] || continue
    echo "$t,${NAMES[$i]},$pid,$vals" >>"$RSS_CSV"
    last_rss[${NAMES[$i]}]=${vals%%,*}
  done
}

status_file="$LOGDIR/status.txt"
poll_status() { run ctl status >"$status_file" 2>/dev/null; }
status_field() { sed -n "s/^$1: //p" "$status_file"; }
# "none", or the latched trips (indented lines after the header) joined by "; "
status_trips() {
  sed -n '/^latched trips:/,$p' "$status_file" | sed '1s/^latched trips: *//; s/^ *//' |
    sed '/^$/d' | paste -sd';' | sed 's/;/; /g'
}

levitated=0
if ! arm_when_ready; then
  fail "could not arm (logs: $LOGDIR)"
elif ! run ctl levitate >/dev/null || ! run ctl wait levitating --timeout 30 >/dev/null; then
  fail "could not levitate"
else
  levitated=1
fi

accepted=0
rejected=0
active=servo
seq0=0
if [ "$levitated" = 1 ]; then
  poll_status && seq0=$(status_field "last plant seq")
  T0=$EPOCHREALTIME
  SECONDS=0
  say "levitating under servo at plant seq $seq0; soak clock starts"
  sample_rss
  next_sample=$SOAK_SAMPLE_S
  next_switch=$SOAK_SWITCH_S
  next_progress=$SOAK_PROGRESS_S
  while [ "$SECONDS" -lt "$SOAK_SECONDS" ] && [ "$interrupted" = 0 ]; do
    if dead=$(dead_process); then fail "$dead died (log: $OUT/$dead.log)"; break; fi
    if [ "$SECONDS" -ge "$next_sample" ]; then
      sample_rss
      while [ "$next_sample" -le "$SECONDS" ]; do next_sample=$((next_sample + SOAK_SAMPLE_S)); done
    fi
    if [ "$SECONDS" -ge "$next_switch" ]; then
      target=$([ "$active" = servo ] && echo pd || echo servo)
      if answer=$(run ctl activate "$target" 2>&1); then
        accepted=$((accepted + 1))
        active=$target
      else
        rejected=$((rejected + 1))
        say "switch to $target rejected: $answer"
      fi
      echo "$(elapsed) $target: $answer" >>"$LOGDIR/switches.log"
      while [ "$next_switch" -le "$SECONDS" ]; do next_switch=$((next_switch + SOAK_SWITCH_S)); done
    fi
    if [ "$SECONDS" -ge "$next_progress" ]; then
      if poll_status; then
        state=$(status_field state)
        seq=$(status_field "last plant seq")
        say "$(printf '%02d:%02d' $((SECONDS / 60)) $((SECONDS % 60))) seq $seq, $(awk -v d=$((seq - seq0)) -v t="$(elapsed)" \
          'BEGIN{printf "%.1f s simulated, %.3fx real time", d * 1e-4, d * 1e-4 / t}'); RSS KiB:$(
          for n in "${NAMES[@]}"; do printf ' %s %s' "$n" "${last_rss[$n]:-?}"; done); switches $accepted ok, $rejected rejected; $state"
        if [ "$state" != LEVITATING ]; then
          fail "supervisor left LEVITATING: $state, trips: $(status_trips)"
          break
        fi
      else
        say "no status from the supervisor"
      fi
      while [ "$next_progress" -le "$SECONDS" ]; do next_progress=$((next_progress + SOAK_PROGRESS_S)); done
    fi
    pause 1
  done
  sample_rss
fi
wall_s=$(elapsed)
[ "$interrupted" = 1 ] && fail "interrupted after $wall_s s"
seq_end=$seq0
poll_status && seq_end=$(status_field "last plant seq")

# The end phase: land, then the supervisor alone (it closes the recording while the plant and
# the controllers still run), then the rest.
if [ "$interrupted" = 1 ]; then
  say "interrupted: waiting for the guard's landing and the processes' own stop"
  wait_exit 150 "${PIDS[@]}"
fi
sup_pid=${PIDS[0]}
final_trips=
if kill -0 "$sup_pid" 2>/dev/null; then
  say "landing"
  if ! { run ctl land >/dev/null 2>&1 && run ctl wait idle --timeout 30 >/dev/null 2>&1; }; then
    [ "$interrupted" = 1 ] || fail "no clean landing (land, then IDLE within 30 s)"
  fi
  poll_status && final_trips=$(status_trips)
fi
stop_processes "$sup_pid" || fail "supervisor needed SIGKILL: the recording may not be closed"
stop_processes "${PIDS[@]:1}" || fail "plant_server or a controller needed SIGKILL"
wait 2>/dev/null || true

recording=
for f in "$LOGDIR"/*.mcap; do [ -e "$f" ] && recording=$f; done  # one supervisor, one file
if [ -z "$recording" ]; then
  fail "no recording (log: $OUT/supervisor.log)"
else
  mv "$recording" "$OUT/"
  recording="$OUT/$(basename "$recording")"
  "$BIN/maglev-review" summary --json "$recording" >"$OUT/summary.json" ||
    fail "maglev-review could not read $recording"
  "$BIN/maglev-review" summary "$recording" | sed 's/^/  /' || true
fi
grep -h "stopped after\|loop figures" "$LOGDIR/plant_server.log" | sed 's/^.*plant_server: /  plant: /' || true
grep -h "recorder: closed" "$LOGDIR/supervisor.log" | sed 's/^.*recorder: /  supervisor: /' || true
plant_line=$(grep -h "stopped after" "$LOGDIR/plant_server.log" || true)
recorder_line=$(grep -h "recorder: closed" "$LOGDIR/supervisor.log" || true)

set +e
python3 tests/soak/report.py \
  --csv "$RSS_CSV" --summary "$OUT/summary.json" --svg "$OUT/rss.svg" \
  --wall-s "$wall_s" --sim-s "$(awk -v d=$((seq_end - seq0)) 'BEGIN{print d * 1e-4}')" --warmup-s "$SOAK_WARMUP_S" --max-slope-kib-h "$SOAK_MAX_SLOPE_KIB_H" \
  --switches "$accepted" --rejected "$rejected" --final-trips "${final_trips:-?}" \
  --plant-log-line "$plant_line" --recorder-log-line "$recorder_line" \
  "${failures[@]/#/--failure=}"
verdict=$?
set -e
say "output: $OUT (rss.csv, rss.svg, summary.json, the recording, the logs)"
[ "$interrupted" = 1 ] && exit 130
exit "$verdict"
