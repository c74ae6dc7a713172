#!/usr/bin/env bash
# End-to-end loop figures of the real system — plant_server (realtime) + two controller_nodes
# (servo active, PD in shadow) + supervisor over Fast DDS — next to a raw UDP loopback
# ping-pong at the same 10 kHz pacing, measured in the same run, without and with SCHED_FIFO.
# The rig is held ARMED: the controllers answer every sample as they would when levitating,
# but no trip can end the measurement early. "late" = the answer to sample k had not arrived
# by tick k+1 (a deadline miss, had the coils been driven).
#   bench/loop-bench.sh [build-dir] [seconds]
set -uo pipefail
cd "$(dirname "$0")/.."
BUILD=${1:-build}
RUN_S=${2:-5}
BIN="$BUILD/bin"
export MAGLEV_DDS_DOMAIN=${MAGLEV_DDS_DOMAIN:-9}
ctl() { "$BIN/supervisor" ctl "$@"; }

dds_run() {  # extra realtime flags
  local rt=$1 log
  log=$(mktemp -d)
  fastdds shm clean >/dev/null 2>&1 || true
  "$BIN/supervisor" run --config config/supervisor/ball.yaml --recordings-dir "$log" >"$log/supervisor.log" 2>&1 &
  local sup=$!
  "$BIN/plant_server" --rig config/rigs/ball.yaml --mode realtime $rt >"$log/plant.log" 2>&1 &
  local plant=$!
  "$BIN/controller_node" --config config/controllers/ball_servo.yaml $rt >"$log/servo.log" 2>&1 &
  local servo=$!
  # The PD answers every sample in shadow, as the second controller of every experiment does.
  "$BIN/controller_node" --config config/controllers/ball_pd.yaml $rt >"$log/pd.log" 2>&1 &
  local pd=$!
  for _ in $(seq 50); do ctl arm >/dev/null 2>&1 && break; sleep 0.2; done
  sleep "$RUN_S"
  kill -INT $servo $pd $plant; wait $servo $pd $plant 2>/dev/null
  kill -INT $sup; wait $sup 2>/dev/null
  local figures
  figures=$(grep -h "loop figures" "$log/plant.log" | sed 's/.*loop figures: //; s/; wake-up/\n    wake-up/')
  echo "fast dds loop (${rt:-SCHED_OTHER}): $figures"
  rm -rf "$log"
}

echo "== maglev-hil loop benchmark: $(nproc) cores, $(uname -r), ${RUN_S} s per run =="
"$BIN/udp_pingpong" --seconds "$RUN_S"
dds_run ""
if "$BIN/udp_pingpong" --seconds 0.01 --sched-fifo 2>&1 | grep -q "(SCHED_FIFO)"; then
  "$BIN/udp_pingpong" --seconds "$RUN_S" --sched-fifo
  dds_run "--sched-fifo"
else
  echo "SCHED_FIFO not permitted here (needs root or CAP_SYS_NICE): skipped"
fi
