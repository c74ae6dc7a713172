#!/bin/sh
# Runs the MCAP conformance check with the official TypeScript reader.
#
# Usage: run_conformance.sh WRITER_EXE SOURCE_DIR WORK_DIR
# Copies package.json/package-lock.json/check.mjs to WORK_DIR (in the build
# tree), installs the pinned packages there with `npm ci` (once; reused while
# the lock file is unchanged), writes the test files with WRITER_EXE and checks
# each with check.mjs. Exits 77 (ctest SKIP_RETURN_CODE) when node/npm are
# missing or the npm registry is unreachable, so offline builds do not fail.
set -u
WRITER=$1
SRC=$2
WORK=$3
SKIP=77

for tool in node npm; do
  if ! command -v "$tool" >/dev/null 2>&1; then
    echo "SKIP: '$tool' not found; install Node.js >= 18 and npm to run the MCAP conformance check"
    exit $SKIP
  fi
done

mkdir -p "$WORK" || exit 1
cp "$SRC/package.json" "$SRC/package-lock.json" "$SRC/check.mjs" "$WORK/" || exit 1

MARKER="$WORK/node_modules/.maglev-installed-lock.json"
if ! cmp -s "$WORK/package-lock.json" "$MARKER"; then
  # Short network timeouts: an offline machine should skip in seconds, not minutes.
  if ! npm ci --prefix "$WORK" --no-audit --no-fund --prefer-offline --loglevel=error \
      --fetch-retries=1 --fetch-timeout=15000 >"$WORK/npm-ci.log" 2>&1; then
    cat "$WORK/npm-ci.log"
    if grep -qiE 'ENOTFOUND|EAI_AGAIN|ETIMEDOUT|ECONNREFUSED|ECONNRESET|ENETUNREACH|EHOSTUNREACH|network|offline|socket hang up' \
        "$WORK/npm-ci.log"; then
      echo "SKIP: npm registry unreachable; MCAP conformance check not run"
      exit $SKIP
    fi
    echo "FAIL: npm ci failed (see above)"
    exit 1
  fi
  cp "$WORK/package-lock.json" "$MARKER"
fi

"$WRITER" "$WORK" || { echo "FAIL: $WRITER could not write the test files"; exit 1; }
status=0
for case in zstd none empty; do
  node "$WORK/check.mjs" "$WORK/$case.mcap" "$WORK/$case.json" || status=1
done
exit $status
