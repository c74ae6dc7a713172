#!/usr/bin/env bash
# The dashboard gateway's CPU at a true 10 kHz (issue "dashboard": <= 10 % of one core with one
# browser attached), next to the same gateway's CPU with no browser, measured in the same run.
# The rig runs realtime and ARMED (plant_server, servo and PD answering every sample,
# supervisor recording), so plant/trace carries 10,000 ticks a second whatever the deadlines do;
# the browser is Debian's chromium, headless, on the live view (dashboard/web/e2e/watch.mjs).
#   bench/gateway-bench.sh [build-dir] [seconds per phase (20)]
set -uo pipefail
cd "$(dirname "$0")/.."
BUILD=${1:-build}
RUN_S=${2:-20}
BIN="$BUILD/bin"
export MAGLEV_DDS_DOMAIN=${MAGLEV_DDS_DOMAIN:-11}
WORK=$(mktemp -d)
ROWS="$WORK/rows"
: >"$ROWS"
. bench/rig.sh

[ -f "$BUILD/dashboard/web/index.html" ] || { echo "gateway-bench: build the web app first (make)" >&2; exit 1; }
[ -x /usr/bin/chromium ] || [ -n "${MAGLEV_CHROMIUM:-}" ] ||
  { echo "gateway-bench: needs chromium (deploy/install-deps.sh --test)" >&2; exit 1; }

start_system realtime config/rigs/ball.yaml ball config/supervisor/ball.yaml \
  "config/controllers/ball_servo.yaml config/controllers/ball_pd.yaml" "" "" || exit 1
"$BIN/maglev-gateway" --rig ball --port 0 --web-root "$BUILD/dashboard/web" >"$LOG/gateway.log" 2>&1 &
GW=$!
PIDS+=("$GW")
url=""
for _ in $(seq 100); do
  url=$(sed -n 's/^  viewer: *//p' "$LOG/gateway.log")
  [ -n "$url" ] && break
  sleep 0.1
done
[ -n "$url" ] || { echo "gateway-bench: the gateway did not start: $(cat "$LOG/gateway.log")" >&2; exit 1; }
sleep 2

# phase SECONDS -> GW_CPU (% of a core) and TICK_HZ (plant ticks per wall second)
phase() {
  local g0 g1 q0 q1 t0 t1
  g0=$(cpu_ticks "$GW"); q0=$(ctl status 2>/dev/null | sed -n 's/^last plant seq: \([0-9]*\).*/\1/p')
  t0=$(date +%s.%N)
  sleep "$1"
  g1=$(cpu_ticks "$GW"); q1=$(ctl status 2>/dev/null | sed -n 's/^last plant seq: \([0-9]*\).*/\1/p')
  t1=$(date +%s.%N)
  local s; s=$(awk -v a="$t0" -v b="$t1" 'BEGIN{print b-a}')
  GW_CPU=$(pct_of_core "$g0" "$g1" "$s")
  TICK_HZ=$(awk -v a="${q0:-0}" -v b="${q1:-0}" -v s="$s" 'BEGIN{printf "%.0f", (b-a)/s}')
}

phase "$RUN_S"
IDLE_CPU=$GW_CPU
note "no browser: gateway ${IDLE_CPU} % of a core, plant at ${TICK_HZ} ticks/s"
node dashboard/web/e2e/watch.mjs "$url" "$((RUN_S + 8))" >"$LOG/watch.log" 2>&1 &
WATCH=$!
sleep 6  # the browser starts and the page connects
phase "$RUN_S"
wait "$WATCH"
note "one browser: gateway ${GW_CPU} % of a core, plant at ${TICK_HZ} ticks/s; $(tail -1 "$LOG/watch.log")"
stop_system
kill -INT "$GW" 2>/dev/null; wait "$GW" 2>/dev/null
PIDS=()

echo "== maglev-hil gateway benchmark ($RUN_S s per phase, plant realtime at ${TICK_HZ} ticks/s)"
printf '%-40s %10s %-14s %10s %-26s %8s\n' figure value unit baseline "baseline is" goal
printf '%-40s %10s %-14s %10s %-26s %8s\n' "gateway CPU, one browser on the live view" "$GW_CPU" "% of a core" \
  "$IDLE_CPU" "the gateway, no browser" "<= 10"
awk -v v="$GW_CPU" 'BEGIN{exit !(v <= 10)}' && echo "goal met" || echo "goal NOT met"
