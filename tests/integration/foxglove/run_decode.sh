#!/bin/sh
# Decodes a recording with Foxglove's own OMG IDL parser and CDR reader (decode.mjs).
#
# Usage: run_decode.sh SOURCE_DIR WORK_DIR FILE.mcap [LAYOUT.json]
# With a layout, also checks that layout's message paths against the file (layout.mjs).
# Installs the pinned npm packages into WORK_DIR (in the build tree) once, reused while
# the lock file is unchanged. Exits 77 when node/npm are missing or the registry is
# unreachable, so an offline machine reports a skip rather than a failure.
set -u
SRC=$1
WORK=$2
FILE=$3
LAYOUT=${4:-}
SKIP=77
for tool in node npm; do
  command -v "$tool" >/dev/null 2>&1 || { echo "SKIP: '$tool' not found"; exit $SKIP; }
done
mkdir -p "$WORK" || exit 1
cp "$SRC/package.json" "$SRC/package-lock.json" "$SRC/decode.mjs" "$SRC/layout.mjs" "$WORK/" || exit 1
MARKER="$WORK/node_modules/.maglev-installed-lock.json"
if ! cmp -s "$WORK/package-lock.json" "$MARKER"; then
  if ! npm ci --prefix "$WORK" --no-audit --no-fund --prefer-offline --loglevel=error \
      --fetch-retries=1 --fetch-timeout=15000 >"$WORK/npm-ci.log" 2>&1; then
    cat "$WORK/npm-ci.log"
    if grep -qiE 'ENOTFOUND|EAI_AGAIN|ETIMEDOUT|ECONNREFUSED|ECONNRESET|ENETUNREACH|network|offline' "$WORK/npm-ci.log"; then
      echo "SKIP: npm registry unreachable"
      exit $SKIP
    fi
    exit 1
  fi
  cp "$WORK/package-lock.json" "$MARKER"
fi
node "$WORK/decode.mjs" "$FILE" || exit 1
if [ -n "$LAYOUT" ]; then node "$WORK/layout.mjs" "$LAYOUT" "$FILE" || exit 1; fi
