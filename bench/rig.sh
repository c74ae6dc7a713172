# Sourced by the benchmarks (loop-bench.sh, gateway-bench.sh): start a rig's processes ARMED,
# read their CPU time, stop them. The caller sets BIN and WORK, and may set PLACEMENT="P S D V"
# (CPUs for plant, servo, PD and supervisor) and PLANT_EXTRA (flags for every plant_server).
# shellcheck shell=bash
PIDS=()
cleanup() {
  [ ${#PIDS[@]} -gt 0 ] && kill -INT "${PIDS[@]}" 2>/dev/null
  wait 2>/dev/null
  rm -rf "$WORK"
}
trap cleanup EXIT
ctl() { "$BIN/supervisor" ctl --rig "$RIG_NAME" "$@"; }
note() { echo "  $*" >&2; }

# row NAME FIGURE UNIT BASELINE BASELINE_NAME GOAL [value]: GOAL is "<=X" or ">=X", on the
# ratio to the baseline when one is given (unless the 7th argument says "value"), else on the
# figure itself.
row() { echo "$1|$2|$3|$4|$5|$6|${7:-}" >>"$ROWS"; }

# PLACEMENT="P S D V" pins plant, servo, PD and supervisor (whole processes) to those CPUs.
PLACEMENT=""
pin() {  # index 1..4
  [ -n "$PLACEMENT" ] || return 0
  local cpus=($PLACEMENT)
  echo "taskset -c ${cpus[$(($1 - 1))]}"
}

cpu_ticks() { awk '{printf "%d", $14 + $15}' "/proc/$1/stat" 2>/dev/null || echo 0; }
pct_of_core() {  # ticks0 ticks1 seconds
  awk -v a="$1" -v b="$2" -v s="$3" -v hz="$(getconf CLK_TCK)" 'BEGIN{printf "%.1f", 100*(b-a)/hz/s}'
}

# start_system MODE RIG_YAML RIG_NAME SUPERVISOR_YAML "CONTROLLER_YAML..." PLANT_FLAGS CTL_FLAGS
start_system() {
  local mode=$1 rig=$2 sup_cfg=$4 controllers=$5 plant_flags=$6 ctl_flags=$7 c
  RIG_NAME=$3
  LOG=$(mktemp -d "$WORK/run.XXXX")
  fastdds shm clean >/dev/null 2>&1 || true
  deploy/shm-clean.sh >/dev/null 2>&1 || true
  $(pin 4) "$BIN/supervisor" run --config "$sup_cfg" --recordings-dir "$LOG" >"$LOG/supervisor.log" 2>&1 &
  SUP=$!
  CONTROLLERS=()
  local i=2
  for c in $controllers; do
    $(pin $i) "$BIN/controller_node" --config "$c" $ctl_flags >"$LOG/$(basename "$c" .yaml).log" 2>&1 &
    CONTROLLERS+=($!)
    i=$((i + 1))
  done
  $(pin 1) "$BIN/plant_server" --rig "$rig" --mode "$mode" $plant_flags ${PLANT_EXTRA:-} >"$LOG/plant.log" 2>&1 &
  PLANT=$!
  PIDS=("$SUP" "${CONTROLLERS[@]}" "$PLANT")
  for _ in $(seq 50); do ctl arm >/dev/null 2>&1 && return 0; sleep 0.2; done
  note "could not arm (logs: $LOG)"
  return 1
}
controllers_cpu_ticks() {  # the controller processes' CPU time together [clock ticks]
  local c sum=0
  for c in "${CONTROLLERS[@]}"; do sum=$((sum + $(cpu_ticks "$c"))); done
  echo "$sum"
}
stop_system() {
  kill -INT "${CONTROLLERS[@]}" "$PLANT" 2>/dev/null
  wait "${CONTROLLERS[@]}" "$PLANT" 2>/dev/null
  kill -INT "$SUP" 2>/dev/null
  wait "$SUP" 2>/dev/null
  PIDS=()
}
figure() {  # sed expression on the plant's "loop figures" line
  sed -n "s/.*loop figures: .*$1.*/\\1/p" "$LOG/plant.log" | tail -1
}

