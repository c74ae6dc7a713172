#!/usr/bin/env bash
# Where the 10 kHz DDS loop's time goes: the ball rig ARMED in realtime with the servo active and
# the PD in shadow (two answers per sample, as in every experiment), recorded with
# `perf sched` for a few seconds. Prints, per process and thread, how often it was switched in
# and how much CPU it ran, both per plant tick, next to the loop's own figures of the same run.
# Needs linux-perf and root (or perf_event_paranoid <= 1).
#   bench/loop-profile.sh [build-dir] [seconds] [extra plant/controller flags]
set -uo pipefail
cd "$(dirname "$0")/.."
BUILD=${1:-build}
RUN_S=${2:-3}
RT=${3:-}
BIN="$BUILD/bin"
export MAGLEV_DDS_DOMAIN=${MAGLEV_DDS_DOMAIN:-11}
command -v perf >/dev/null || { echo "loop-profile: needs perf (Debian: linux-perf)" >&2; exit 2; }
ctl() { "$BIN/supervisor" ctl "$@"; }
dir=$(mktemp -d)
fastdds shm clean >/dev/null 2>&1 || true
deploy/shm-clean.sh >/dev/null 2>&1 || true
"$BIN/supervisor" run --config config/supervisor/ball.yaml --recordings-dir "$dir" >"$dir/supervisor.log" 2>&1 &
sup=$!
"$BIN/plant_server" --rig config/rigs/ball.yaml --mode realtime $RT >"$dir/plant.log" 2>&1 &
plant=$!
"$BIN/controller_node" --config config/controllers/ball_servo.yaml $RT >"$dir/servo.log" 2>&1 &
servo=$!
"$BIN/controller_node" --config config/controllers/ball_pd.yaml $RT >"$dir/pd.log" 2>&1 &
pd=$!
for _ in $(seq 50); do ctl arm >/dev/null 2>&1 && break; sleep 0.2; done
sleep 1
perf sched record -q -o "$dir/sched.data" -- sleep "$RUN_S" >/dev/null 2>&1
# perf names threads by comm and tid only: map each tid to its process while they still run.
for pair in "plant:$plant" "servo:$servo" "pd:$pd" "supervisor:$sup"; do
  for t in /proc/${pair#*:}/task/*; do echo "${t##*/} ${pair%%:*}"; done
done >"$dir/tids"
kill -INT $servo $pd $plant; wait $servo $pd $plant 2>/dev/null
kill -INT $sup; wait $sup 2>/dev/null
ticks=$((RUN_S * 10000))
echo "== loop profile: $(nproc) cores, $(uname -r), ${RUN_S} s ARMED realtime ${RT:-SCHED_OTHER}, $ticks ticks"
grep -h "loop figures" "$dir/plant.log" | sed 's/.*loop figures: /loop: /'
# perf sched timehist -s: one row per thread "comm[tid/pid]  parent  sched-in  run-time(ms) ...".
perf sched timehist -i "$dir/sched.data" -s 2>/dev/null |
  awk -v ticks="$ticks" -v tids="$dir/tids" '
    BEGIN { while ((getline line < tids) > 0) { split(line, f, " "); who[f[1]] = f[2] } }
    /^Terminated tasks/ { exit }
    $1 ~ /\[[0-9]+(\/[0-9]+)?\]$/ && NF >= 4 {
      tid = $1; sub(/.*\[/, "", tid); sub(/[\/\]].*/, "", tid)
      if (!(tid in who)) next
      w = who[tid]; sw = $3; run_ms = $4
      if (sw / ticks >= 0.01)
        printf "  %-10s thread %-8s switched in %6.2f /tick, runs %6.1f us/tick\n", w, tid, sw / ticks, run_ms * 1000 / ticks
      tsw[w] += sw; trun[w] += run_ms
    }
    END {
      for (w in tsw) printf "%-10s all threads: switched in %6.2f /tick, runs %6.1f us/tick\n", w, tsw[w] / ticks, trun[w] * 1000 / ticks
    }'
rm -rf "$dir"
