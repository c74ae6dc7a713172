#!/usr/bin/env bash
# What DDS Security costs the 10 kHz loop (issue "authority"): the plant, servo (active) and PD
# (shadow) and the supervisor, realtime ARMED, each run with identities from a lab PKI made by
# deploy/security/make-lab-pki.sh, once per protection of the loop topics (plant/sample,
# controller/command: none = authenticated and access-controlled only, sign = GMAC origin
# authentication, encrypt = AES-GCM), next to the unsecured loop over DDS only (what Security
# runs on: it turns the loop channel and data sharing off) and the unsecured default (loop
# channel) in the same run. Lockstep rates with servo + PD on the ball too.
#   bench/security-bench.sh [build-dir] [seconds per realtime run (20)] [seconds per rate run (10)]
set -uo pipefail
cd "$(dirname "$0")/.."
BUILD=${1:-build}
RUN_S=${2:-20}
RATE_S=${3:-10}
BIN="$BUILD/bin"
export MAGLEV_DDS_DOMAIN=${MAGLEV_DDS_DOMAIN:-9}
WORK=$(mktemp -d)
PIDS=()
cleanup() {
  [ ${#PIDS[@]} -gt 0 ] && kill -INT "${PIDS[@]}" 2>/dev/null
  wait 2>/dev/null
  rm -rf "$WORK"
}
trap cleanup EXIT
note() { echo "  $*" >&2; }
PKI=""  # the PKI of the run being made ("" = unsecured)
as() { [ -n "$PKI" ] && echo "env MAGLEV_DDS_IDENTITY=$PKI/$1"; }
ctl() { $(as operator) "$BIN/supervisor" ctl --rig ball "$@"; }

start_system() {  # MODE PLANT_FLAGS CTL_FLAGS
  LOG=$(mktemp -d "$WORK/run.XXXX")
  deploy/shm-clean.sh >/dev/null 2>&1 || true
  $(as supervisor) "$BIN/supervisor" run --config config/supervisor/ball.yaml \
    --recordings-dir "$LOG" >"$LOG/supervisor.log" 2>&1 &
  SUP=$!
  $(as servo) "$BIN/controller_node" --config config/controllers/ball_servo.yaml $3 >"$LOG/servo.log" 2>&1 &
  C1=$!
  $(as pd) "$BIN/controller_node" --config config/controllers/ball_pd.yaml $3 >"$LOG/pd.log" 2>&1 &
  C2=$!
  $(as plant) "$BIN/plant_server" --rig config/rigs/ball.yaml --mode "$1" $2 >"$LOG/plant.log" 2>&1 &
  PLANT=$!
  PIDS=("$SUP" "$C1" "$C2" "$PLANT")
  # Each ctl is a participant of its own: with Security it is authenticated by every peer first.
  for _ in $(seq 60); do
    timeout 10 $(as operator) "$BIN/supervisor" ctl --rig ball arm >/dev/null 2>&1 && return 0
    sleep 0.5
  done
  note "could not arm (logs: $LOG)"
  stop_system
  return 1
}
stop_system() {
  kill -INT "$C1" "$C2" "$PLANT" 2>/dev/null
  wait "$C1" "$C2" "$PLANT" 2>/dev/null
  kill -INT "$SUP" 2>/dev/null
  wait "$SUP" 2>/dev/null
  PIDS=()
}
figure() { sed -n "s/.*loop figures: .*$1.*/\\1/p" "$LOG/plant.log" | tail -1; }

ROWS="$WORK/rows"
: >"$ROWS"
measure() {  # LABEL PLANT_FLAGS CTL_FLAGS
  local late="nan" p50="nan" p99="nan" write="nan" rate="nan" q0 q1 t0 t1
  if start_system realtime "$2" "$3"; then
    sleep "$RUN_S"
    stop_system
    p50=$(figure 'round trip p50 \([0-9.]*\) us')
    p99=$(figure 'round trip p50 [0-9.]* us, p99 \([0-9.]*\) us')
    write=$(figure 'the sample write p50 \([0-9.]*\) us')
    late=$(sed -n 's/.*over \([0-9]*\) answers (\([0-9]*\) late).*/\1 \2/p' "$LOG/plant.log" |
      awk '{ if ($1 + $2 > 0) printf "%.3f", 100*$2/($1+$2); else print "nan" }')
  fi
  if start_system lockstep "$2" "$3" && ctl levitate >/dev/null 2>&1 &&
    ctl wait levitating --timeout 20 >/dev/null 2>&1; then
    q0=$(ctl status 2>/dev/null | sed -n 's/^last plant seq: \([0-9]*\).*/\1/p')
    t0=$(date +%s.%N)
    sleep "$RATE_S"
    q1=$(ctl status 2>/dev/null | sed -n 's/^last plant seq: \([0-9]*\).*/\1/p')
    t1=$(date +%s.%N)
    rate=$(awk -v a="$q0" -v b="$q1" -v t0="$t0" -v t1="$t1" 'BEGIN{printf "%.2f", (b-a)/1e4/(t1-t0)}')
  fi
  [ ${#PIDS[@]} -gt 0 ] && stop_system
  note "$1: late $late %, round trip p50 $p50 / p99 $p99 us, sample write p50 $write us, lockstep ${rate}x"
  echo "$1|$late|$p50|$p99|$write|$rate" >>"$ROWS"
}

echo "== maglev-hil DDS Security benchmark: $(nproc) cores, realtime ARMED runs ${RUN_S} s, lockstep runs ${RATE_S} s ==" >&2
PKI=""
measure "unsecured, loop channel (default)" "" ""
measure "unsecured, DDS only" "--loop-channel off" "--loop-channel dds"
for protection in ${PROTECTIONS:-none sign encrypt rtps-sign}; do
  PKI="$WORK/pki-$protection"
  deploy/security/make-lab-pki.sh "$PKI" --loop-protection "$protection" >/dev/null 2>&1 ||
    { note "make-lab-pki.sh failed"; exit 1; }
  measure "Security, loop topics $protection" "" ""
done

printf "\n%-36s %9s %9s %9s %12s %10s\n" "loop" "late [%]" "RTT p50" "RTT p99" "write p50" "lockstep"
while IFS='|' read -r name late p50 p99 write rate; do
  printf "%-36s %9s %6s us %6s us %9s us %8s x\n" "$name" "$late" "$p50" "$p99" "$write" "$rate"
done <"$ROWS"
