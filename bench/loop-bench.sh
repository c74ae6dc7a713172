#!/usr/bin/env bash
# The loop-timing figures of the real system — plant_server + two controller_nodes (servo
# active, PD in shadow: two answers per sample, as in every experiment) + supervisor (recording)
# over Fast DDS — each printed next to its baseline measured in the same run, with the ratio and
# the goal of issue "loop timing", as one table.
#
# Realtime rows hold the rig ARMED (the controllers answer every sample as when levitating, but
# no trip can end the measurement) and count an answer as late when it was not in by the next
# tick: a deadline miss, had the coils been driven. The baseline is `udp_pingpong`, a raw UDP
# loopback ping-pong at the same 10 kHz pacing with the same definition of a miss. Lockstep and
# paced rows levitate the object and read the plant's tick rate from the supervisor.
#   bench/loop-bench.sh [build-dir] [seconds per realtime run (60)] [seconds per rate run (20)]
# BENCH_ROWS=quick measures only the SCHED_OTHER realtime rows and the ball's lockstep and paced rates
# (for A/B runs of a transport setting, bench/transport-ab.sh). PLANT_EXTRA: flags added to
# every plant_server.
set -uo pipefail
cd "$(dirname "$0")/.."
BUILD=${1:-build}
RUN_S=${2:-60}
RATE_S=${3:-20}
BIN="$BUILD/bin"
export MAGLEV_DDS_DOMAIN=${MAGLEV_DDS_DOMAIN:-9}
WORK=$(mktemp -d)
ROWS="$WORK/rows"
: >"$ROWS"
# The rig's processes: start_system, stop_system, their CPU time (bench/rig.sh).
. bench/rig.sh

# udp FLAGS -> sets U_MISS (%) and U_P99 (us)
udp() {
  local out
  out=$($(pin 1) "$BIN/udp_pingpong" --seconds "$RUN_S" $1 2>&1 | grep "deadline misses")
  note "$out"
  U_P99=$(sed -n 's/.*p99 \([0-9.]*\) us.*/\1/p' <<<"$out")
  U_MISS=$(sed -n 's/.*deadline misses \([0-9]*\) of \([0-9]*\) ticks.*/\1 \2/p' <<<"$out" |
    awk '{printf "%.4f", 100*$1/$2}')
}

# realtime LABEL PLANT_FLAGS CONTROLLER_FLAGS -> sets D_MISS D_P99 and the tick figures
realtime() {
  start_system realtime config/rigs/ball.yaml ball config/supervisor/ball.yaml \
    "config/controllers/ball_servo.yaml config/controllers/ball_pd.yaml" "$2" "$3" || return 1
  sleep 1
  local s0 s1 s1b s2 half
  half=$(awk -v s="$RUN_S" 'BEGIN{printf "%.1f", s/2}')
  local c0 c2 t0 t2
  s0=$(cpu_ticks "$SUP")
  c0=$(controllers_cpu_ticks)
  t0=$(date +%s.%N)
  sleep "$half"
  s1=$(cpu_ticks "$SUP")
  ctl stop-recording >/dev/null 2>&1
  sleep 0.5
  s1b=$(cpu_ticks "$SUP")
  sleep "$half"
  s2=$(cpu_ticks "$SUP")
  c2=$(controllers_cpu_ticks)
  t2=$(date +%s.%N)
  CTL_CPU=$(pct_of_core "$c0" "$c2" "$(awk -v a="$t0" -v b="$t2" 'BEGIN{print b-a}')")
  stop_system
  note "dds loop ($1): $(sed -n 's/.*loop figures: //p' "$LOG/plant.log")"
  D_P99=$(figure 'round trip p50 [0-9.]* us, p99 \([0-9.]*\) us')
  D_MISS=$(sed -n 's/.*over \([0-9]*\) answers (\([0-9]*\) late).*/\1 \2/p' "$LOG/plant.log" |
    awk '{ if ($1 + $2 > 0) printf "%.4f", 100*$2/($1+$2); else print "nan" }')
  T_P50=$(figure 'tick work p50 \([0-9.]*\) us')
  T_P99=$(figure 'tick work p50 [0-9.]* us, p99 \([0-9.]*\) us')
  W_P50=$(figure 'the sample write p50 \([0-9.]*\) us')
  L_P50=$(figure 'the rest p50 \([0-9.]*\) us')
  L_P99=$(figure 'the rest p50 [0-9.]* us, p99 \([0-9.]*\) us')
  C_P50=$(figure 'coils driven p50 \([0-9.]*\) us')
  C_P99=$(figure 'coils driven p50 [0-9.]* us, p99 \([0-9.]*\) us')
  K_P50=$(figure 'wake-up call p50 \([0-9.]*\) us')
  K_P99=$(figure 'wake-up call p50 [0-9.]* us, p99 \([0-9.]*\) us')
  TW_P50=$(figure 'tick work with it p50 \([0-9.]*\) us')
  TW_P99=$(figure 'tick work with it p50 [0-9.]* us, p99 \([0-9.]*\) us')
  REC_CPU=$(pct_of_core "$s0" "$s1" "$half")
  NOREC_CPU=$(pct_of_core "$s1b" "$s2" "$half")
}

# rate MODE RIG_YAML RIG_NAME SUPERVISOR_YAML "CONTROLLERS" PLANT_FLAGS [CONTROLLER_FLAGS]
#   -> RATE (x real time),
# PLANT_CPU (% of a core)
rate() {
  RATE=nan
  PLANT_CPU=nan
  start_system "$1" "$2" "$3" "$4" "$5" "$6" "${7:-}" || return 1
  if ! ctl levitate >/dev/null 2>&1 || ! ctl wait levitating --timeout 15 >/dev/null 2>&1; then
    note "$1 $3: did not levitate (logs: $LOG)"
    stop_system
    return 1
  fi
  sleep 2
  local q0 q1 t0 t1 p0 p1
  p0=$(cpu_ticks "$PLANT")
  t0=$(date +%s.%N)
  q0=$(ctl status 2>/dev/null | sed -n 's/^last plant seq: \([0-9]*\).*/\1/p')
  sleep "$RATE_S"
  q1=$(ctl status 2>/dev/null | sed -n 's/^last plant seq: \([0-9]*\).*/\1/p')
  t1=$(date +%s.%N)
  p1=$(cpu_ticks "$PLANT")
  local state
  state=$(ctl status 2>/dev/null | sed -n 's/^state: //p')
  stop_system
  RATE=$(awk -v a="$q0" -v b="$q1" -v t0="$t0" -v t1="$t1" 'BEGIN{printf "%.3f", (b-a)/1e4/(t1-t0)}')
  PLANT_CPU=$(awk -v a="$p0" -v b="$p1" -v s="$RATE_S" -v hz="$(getconf CLK_TCK)" \
    'BEGIN{printf "%.0f", 100*(b-a)/hz/s}')
  note "$1 $3 $6: ${RATE}x real time, still $state, plant at ${PLANT_CPU} % of a core"
}

echo "== maglev-hil loop benchmark: $(nproc) cores, $(uname -r), realtime runs ${RUN_S} s, rate runs ${RATE_S} s ==" >&2
note "what a system call and a wake-up cost here (bench/wakeup_cost):"
"$BIN/wakeup_cost" --rounds 3000 | sed 's/^/    /' >&2
BALL2="config/controllers/ball_servo.yaml config/controllers/ball_pd.yaml"

udp ""
realtime SCHED_OTHER "" ""
row "realtime deadline misses, SCHED_OTHER" "$D_MISS" "%" "$U_MISS" "raw UDP" "<=1.5"
row "realtime round trip p99, SCHED_OTHER" "$D_P99" "us" "$U_P99" "raw UDP" "<=1.5"
u1_miss=$U_MISS
u1_p99=$U_P99
# Not a goal: the same traffic as the DDS loop (two answers per sample) over raw UDP, for scale.
udp "--responders 2"
row "  raw UDP with 2 responders: misses" "$U_MISS" "%" "$u1_miss" "raw UDP" ""
row "  raw UDP with 2 responders: round trip p99" "$U_P99" "us" "$u1_p99" "raw UDP" ""
row "tick work p50 (sample -> publish -> trace)" "$T_P50" "us" "" "" "<=5"
row "tick work p99" "$T_P99" "us" "" "" "<=20"
row "  of it the sample write p50" "$W_P50" "us" "" "" ""
row "  of it the rest (guard, physics, trace) p50" "$L_P50" "us" "" "" ""
row "  of it the rest p99" "$L_P99" "us" "" "" ""
row "  wake-up to coils driven p50 (before the sample write)" "$C_P50" "us" "" "" ""
row "  wake-up to coils driven p99" "$C_P99" "us" "" "" ""
# Not tick work: the FUTEX_WAKE after the coils are driven, with (under SCHED_OTHER) the woken
# controller running first on the plant's CPU before the call returns.
row "  then the controllers' wake-up call p50 / p99" "$K_P50 / $K_P99" "us" "" "" ""
row "  tick work with the wake-up call p50 / p99" "$TW_P50 / $TW_P99" "us" "" "" ""
row "supervisor CPU at 10 kHz, recording" "$REC_CPU" "% core" "$NOREC_CPU" "not recording" "<=25" value
row "  the two controllers' CPU together" "$CTL_CPU" "% core" "" "" ""

# How much of the wake-up call is the plant's own work: its thread's CPU time in the call (two
# clock_gettime(CLOCK_THREAD_CPUTIME_ID) system calls more per tick, ~1 us each here, which this
# run's figures include). The rest of the call's wall time a woken controller ran on the plant's
# CPU before the call returned.
realtime "--time-wake-on-cpu" "--time-wake-on-cpu" ""
cpu_figure() { sed -n "s/.*on the loop thread's CPU time, .*$1.*/\\1/p" "$LOG/plant.log" | tail -1; }
row "  wake-up call on the plant's CPU p50 / p99 (its wall p99 $K_P99)" \
  "$(cpu_figure 'wake-up call p50 \([0-9.]*\) us') / $(cpu_figure 'wake-up call p50 [0-9.]* us, p99 \([0-9.]*\) us')" "us" "" "" ""
row "  tick work with it, on the plant's CPU, p50 / p99" \
  "$(cpu_figure 'tick work with it p50 \([0-9.]*\) us') / $(cpu_figure 'tick work with it p50 [0-9.]* us, p99 \([0-9.]*\) us')" "us" "" "" ""

# EEVDF's per-thread time slice (Linux >= 6.12, unprivileged): by default the plant's loop thread
# and the controllers' answering threads ask for 100 us, so their wake-ups preempt CPU-bound
# neighbours. The kernel's own slice (~3 ms), as before, for comparison.
realtime "--slice-us 0" "--slice-us 0" "--slice-us 0"
row "  realtime deadline misses, --slice-us 0 (before)" "$D_MISS" "%" "$u1_miss" "raw UDP" ""
row "  realtime round trip p99, --slice-us 0 (before)" "$D_P99" "us" "$u1_p99" "raw UDP" ""
row "  tick work p50 / p99 with it" "$T_P50 / $T_P99" "us" "" "" ""

# The loop as it was before the loop channel: both 10 kHz topics by Fast DDS data sharing.
realtime "DDS only: --loop-channel off" "--loop-channel off" "--loop-channel dds"
row "realtime deadline misses, DDS only (before)" "$D_MISS" "%" "$u1_miss" "raw UDP" ""
row "realtime round trip p99, DDS only (before)" "$D_P99" "us" "$u1_p99" "raw UDP" ""
row "  tick work p50, DDS only (before)" "$T_P50" "us" "" "" ""

if [ "${BENCH_ROWS:-all}" != quick ]; then

# The isolation option of issue "fault isolation": the sample written by a thread of its own.
realtime "--sample-writer thread" "--sample-writer thread" ""
row "realtime deadline misses, --sample-writer thread" "$D_MISS" "%" "$u1_miss" "raw UDP" "<=1.5"
row "realtime round trip p99, --sample-writer thread" "$D_P99" "us" "$u1_p99" "raw UDP" "<=1.5"
row "  tick work p50 with it (sample hand-off)" "$T_P50" "us" "" "" "<=5"

# The isolated plant (the default with real rig I/O): plant/sample and controller/command over
# the UDP loopback.
realtime "--peer-isolation on" "--peer-isolation on" ""
row "realtime deadline misses, --peer-isolation on" "$D_MISS" "%" "$u1_miss" "raw UDP" "<=1.5"
row "realtime round trip p99, --peer-isolation on" "$D_P99" "us" "$u1_p99" "raw UDP" "<=1.5"

if [ "$(nproc)" -ge 2 ]; then
  # The active controller and the supervisor on CPU 1, the plant and the shadow PD on CPU 0.
  PLACEMENT="0 1 0 1"
  udp ""
  realtime "placed: plant+PD on CPU 0, servo+supervisor on CPU 1" "" ""
  PLACEMENT=""
  row "realtime deadline misses, placed (option)" "$D_MISS" "%" "$U_MISS" "raw UDP" "<=1.5"
  row "realtime round trip p99, placed (option)" "$D_P99" "us" "$U_P99" "raw UDP" "<=1.5"
fi

if "$BIN/udp_pingpong" --seconds 0.01 --sched-fifo 2>&1 | grep -q "(SCHED_FIFO"; then
  udp "--sched-fifo"
  realtime SCHED_FIFO "--sched-fifo --priority 80" "--sched-fifo --priority 70"
  row "realtime deadline misses, SCHED_FIFO" "$D_MISS" "%" "$U_MISS" "raw UDP" "<=1.5"
  row "realtime round trip p99, SCHED_FIFO" "$D_P99" "us" "$U_P99" "raw UDP" "<=1.5"
  row "tick work p50, SCHED_FIFO" "$T_P50" "us" "" "" "<=5"
  row "tick work p99, SCHED_FIFO" "$T_P99" "us" "" "" "<=20"
  row "  then the wake-up call p50 / p99, SCHED_FIFO" "$K_P50 / $K_P99" "us" "" "" ""
  row "  tick work with the wake-up call p50 / p99, SCHED_FIFO" "$TW_P50 / $TW_P99" "us" "" "" ""
else
  note "SCHED_FIFO not permitted here (needs root or CAP_SYS_NICE): its rows are skipped"
fi

fi

rate lockstep config/rigs/ball.yaml ball config/supervisor/ball.yaml "$BALL2" ""
row "lockstep, ball, servo + PD" "$RATE" "x rt" "" "" ">=2"
base_cpu=$PLANT_CPU
base_rate=$RATE
rate lockstep config/rigs/ball.yaml ball config/supervisor/ball.yaml "$BALL2" "--loop-channel off" \
  "--loop-channel dds"
row "  lockstep, ball, DDS only (before)" "$RATE" "x rt" "$base_rate" "loop channel" ""
if [ "${BENCH_ROWS:-all}" != quick ]; then
rate lockstep config/rigs/ball.yaml ball config/supervisor/ball.yaml "$BALL2" "--answer-poll-us 30"
row "lockstep, ball, --answer-poll-us 30 (option)" "$RATE" "x rt" "" "" ">=2"
row "  its plant CPU (baseline: without the option)" "$PLANT_CPU" "% core" "$base_cpu" "no poll" ""
rate lockstep config/rigs/flexible_plate.yaml flexible_plate config/supervisor/flexible_plate.yaml \
  config/controllers/flexible_plate_pid.yaml ""
row "lockstep, flexible plate" "$RATE" "x rt" "" "" ">=1"
fi
rate paced config/rigs/ball.yaml ball config/supervisor/ball.yaml "$BALL2" ""
row "paced, ball, servo + PD" "$RATE" "x rt" "" "" ">=0.98"

echo
awk -F'|' '
  function num(x) { return x ~ /^-?[0-9.]+$/ }
  BEGIN {
    printf "%-48s %12s %28s %8s %7s %s\n", "figure", "value", "baseline (same run)", "ratio", "goal", "met"
  }
  {
    name = $1; v = $2; unit = $3; b = $4; bname = $5; goal = $6; on = $7
    value = num(v) ? sprintf("%.3g %s", v, unit) : v
    base = (b != "" && num(b)) ? sprintf("%.3g %s (%s)", b, unit, bname) : (bname != "" ? "n/a (" bname ")" : "")
    ratio = ""
    if (b != "" && num(b) && num(v) && b > 0) ratio = sprintf("%.2fx", v / b)
    met = ""
    if (goal != "" && num(v)) {
      on_ratio = (ratio != "" && on != "value")
      x = on_ratio ? v / b : v
      lim = substr(goal, 3) + 0
      met = (substr(goal, 1, 2) == "<=") ? (x <= lim ? "yes" : "NO") : (x >= lim ? "yes" : "NO")
      goal = goal (on_ratio ? "x" : "")
    } else if (goal != "") met = "NO (no figure)"
    printf "%-48s %12s %28s %8s %7s %s\n", name, value, base, ratio, goal, met
  }' "$ROWS"
if [ -n "${ROWS_OUT:-}" ]; then cp "$ROWS" "$ROWS_OUT"; fi
