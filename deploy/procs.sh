# Sourced (not run) by deploy/demo.sh and tests/soak/run.sh: start the processes of a rig, talk
# to its supervisor, stop them. The caller sets BIN (the build's bin directory) and LOGDIR
# (one log per process) and defines say(); started processes are kept in PIDS and NAMES.
# Safe under `set -e`: nothing here fails the caller except through its return value.
# shellcheck shell=bash

PIDS=()
NAMES=()

ctl() { "$BIN/supervisor" ctl "$@"; }
# Foreground commands run in the background and are waited for: `wait` returns as soon as a
# signal arrives, so a Ctrl-C trap runs at once instead of after the current command (bash
# defers a trap while a foreground child runs, and drops it if the child handled it).
run() { "$@" & wait $!; }
pause() { sleep "$1" & wait $! || true; }
plant_seq() { run ctl status 2>/dev/null | sed -n 's/^last plant seq: \([0-9]*\).*/\1/p'; }

start() {  # name, command...
  local name=$1; shift
  "$@" >"$LOGDIR/$name.log" 2>&1 &
  PIDS+=($!)
  NAMES+=("$name")
  say "started $name (pid $!, log $LOGDIR/$name.log)"
}

# Arming is refused until the plant and the controllers are discovered and tracking; a process
# that died meanwhile never will be (and each try without a supervisor costs ctl's 5 s).
arm_when_ready() {
  local p
  for _ in $(seq 50); do
    for p in "${PIDS[@]}"; do kill -0 "$p" 2>/dev/null || return 1; done
    run ctl arm >/dev/null 2>&1 && return 0
    pause 0.2
  done
  return 1
}

wait_exit() {  # tenths of a second, pid...: waits that long for each to exit by itself
  local tenths=$1 p; shift
  for p in "$@"; do
    for _ in $(seq "$tenths"); do kill -0 "$p" 2>/dev/null || break; sleep 0.1; done
  done
}

# SIGINT in the order given (each process stops cleanly on it), 10 s to exit, then SIGKILL.
# Returns 1 when any of them had to be killed.
stop_processes() {
  local p killed=0
  for p in "$@"; do kill -INT "$p" 2>/dev/null || true; done
  wait_exit 100 "$@"
  for p in "$@"; do
    if kill -0 "$p" 2>/dev/null; then
      kill -KILL "$p" 2>/dev/null || true
      killed=1
    fi
  done
  return "$killed"
}

# The dashboard gateway on PORT (busy: any free port), serving the built browser app and the
# recordings directory; sets GATEWAY_URL to the operator's URL, with its token, and prints it.
# BUILD is the build directory.
start_gateway() {
  local port=$1 log url try
  if [ ! -f "$BUILD/dashboard/web/index.html" ]; then
    say "no dashboard: $BUILD/dashboard/web was not built (npm missing?)"
    return 0
  fi
  for try in "$port" 0; do
    start gateway "$BIN/maglev-gateway" --rig "${GATEWAY_RIG:-ball}" --port "$try" \
      --web-root "$BUILD/dashboard/web" --recordings recordings
    log="$LOGDIR/gateway.log"
    for _ in $(seq 50); do
      url=$(sed -n 's/^  operator: //p' "$log")
      [ -n "$url" ] && break
      kill -0 "${PIDS[-1]}" 2>/dev/null || break
      sleep 0.1
    done
    if [ -n "$url" ]; then
      GATEWAY_URL=$url
      say "dashboard (operator): $url"
      say "dashboard (viewer):   $(sed -n 's/^  viewer: *//p' "$log")"
      return 0
    fi
    say "the gateway did not start on port $try: $(tail -1 "$log")"
  done
  return 0
}
