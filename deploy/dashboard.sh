#!/usr/bin/env bash
# `make dashboard`: the browser UI of a rig that is already running (make demo, or a lab's own
# processes): maglev-gateway in the foreground, on 127.0.0.1, serving the built app and the
# recordings directory. It prints the viewer's and the operator's URL with their tokens; Ctrl-C
# stops it (the rig goes on).
#   RIG (ball), MAGLEV_DDS_DOMAIN, MAGLEV_GATEWAY_PORT (8090), MAGLEV_RECORDINGS (recordings),
#   MAGLEV_GATEWAY_ARGS (e.g. "--listen 0.0.0.0 --tokens /etc/maglev/tokens")
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${1:-build}
web="$BUILD/dashboard/web"
if [ ! -f "$web/index.html" ]; then
  echo "dashboard: $web/index.html is missing: build with 'make' (it needs npm)" >&2
  exit 1
fi
mkdir -p "${MAGLEV_RECORDINGS:-recordings}"
# shellcheck disable=SC2086
exec "$BUILD/bin/maglev-gateway" --rig "${RIG:-ball}" --port "${MAGLEV_GATEWAY_PORT:-8090}" \
  --web-root "$web" --recordings "${MAGLEV_RECORDINGS:-recordings}" ${MAGLEV_GATEWAY_ARGS:-}
