#!/usr/bin/env bash
# End-to-end loop figures of the real system (plant_server + controller_node + supervisor
# over Fast DDS, realtime mode, levitating) next to a raw UDP loopback ping-pong at the
# same 10 kHz pacing, measured in the same run; with and without SCHED_FIFO.
#   bench/loop-bench.sh [build-dir] [seconds]
set -uo pipefail
cd "$(dirname "$0")/.."
BUILD=${1:-build}
SECONDS_PER_RUN=${2:-5}
BIN="$BUILD/bin"
export MAGLEV_DDS_DOMAIN=${MAGLEV_DDS_DOMAIN:-9}
ctl() { "$BIN/supervisor" ctl "$@"; }

dds_run() {  # extra realtime flags
  local rt=$1 log
  log=$(mktemp -d)
  fastdds shm clean >/dev/null 2>&1 || true
  "$BIN/supervisor" run --config supervisor/config/ball.yaml --no-record >"$log/supervisor.log" 2>&1 &
  local sup=$!
  "$BIN/plant_server" --rig config/rigs/ball.yaml --mode realtime $rt >"$log/plant.log" 2>&1 &
  local plant=$!
  "$BIN/controller_node" --config config/controllers/ball_servo.yaml $rt >"$log/servo.log" 2>&1 &
  local servo=$!
  for _ in $(seq 50); do ctl arm >/dev/null 2>&1 && break; sleep 0.2; done
  ctl levitate >/dev/null && ctl wait levitating --timeout 10 >/dev/null
  sleep "$SECONDS_PER_RUN"
  ctl land >/dev/null; ctl wait idle --timeout 10 >/dev/null
  kill -INT $sup $servo $plant; wait $sup $servo $plant 2>/dev/null
  local figures
  figures=$(grep -h "loop figures" "$log/plant.log" | sed 's/.*loop figures: //')
  local misses
  misses=$(grep -h "stopped after" "$log/plant.log" | sed 's/.*deadline misses \([0-9]*\).*/\1/')
  echo "fast dds loop ${rt:-(SCHED_OTHER)}: $figures; deadline misses $misses"
  rm -rf "$log"
}

echo "== maglev-hil loop benchmark, $(nproc) cores, $SECONDS_PER_RUN s per run =="
"$BIN/udp_pingpong" --seconds "$SECONDS_PER_RUN"
dds_run ""
if "$BIN/udp_pingpong" --seconds 0.01 --sched-fifo 2>&1 | grep -q "SCHED_FIFO)"; then
  "$BIN/udp_pingpong" --seconds "$SECONDS_PER_RUN" --sched-fifo
  dds_run "--sched-fifo"
else
  echo "SCHED_FIFO not permitted here (needs root or CAP_SYS_NICE): skipped"
fi
