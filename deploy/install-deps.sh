#!/usr/bin/env bash
# Installs the Debian packages maglev-hil needs to build, test and run — only those
# that are missing, so it is cheap to run before every build. Uses sudo when not root.
set -euo pipefail

packages=(
  build-essential cmake pkg-config git
  libfastrtps-dev fastddsgen fastdds-tools
  libeigen3-dev libspdlog-dev libyaml-cpp-dev libzstd-dev
  libgtest-dev libgmock-dev libbenchmark-dev libcli11-dev nlohmann-json3-dev
  libboost-dev libssl-dev
  openssl

)

# --test: also what only the tests need: a real browser for the dashboard's end-to-end test.
if [ "${1:-}" = "--test" ]; then
  packages+=(chromium)
fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
# Node.js/npm (browser UI and the MCAP conformance check): any install will do; only
# ask Debian for its own when neither is present (its npm conflicts with other builds).
if ! command -v npm >/dev/null 2>&1; then
  missing+=(nodejs npm)
fi
if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null 2>&1; then SUDO="sudo"; else
    echo "install-deps: need root or sudo to install: ${missing[*]}" >&2
    exit 1
  fi
fi
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
