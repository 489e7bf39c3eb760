#!/usr/bin/env bash
# Install the benchmark's npm packages when missing, check that the viewer and the skyscatter
# binary are built, and run bench.mjs with the arguments given, e.g.
#   crates/skyscatter-web/bench/run.sh --frames 10 --out bench.json
set -euo pipefail
bench=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$bench/../../.." && pwd)

# bench.mjs borrows the launch helpers of the browser tests, which import their own playwright-core.
for dir in "$bench" "$root/crates/skyscatter-web/tests"; do
  if [ ! -d "$dir/node_modules" ]; then
    npm ci --prefix "$dir" --no-audit --no-fund
  fi
done

bin=${SKYSCATTER:-$root/target/release/skyscatter}
if [ ! -x "$bin" ]; then
  echo "run.sh: $bin is missing: run scripts/build-web.sh, then cargo build --release" >&2
  exit 1
fi
if [ ! -f "$root/crates/skyscatter-web/dist/index.html" ]; then
  echo "run.sh: the web viewer is not built (crates/skyscatter-web/dist): run scripts/build-web.sh, then cargo build --release" >&2
  exit 1
fi
# `skyscatter view` embeds dist/ when it is compiled: a viewer built after the binary is not served.
if [ "$root/crates/skyscatter-web/dist/index.html" -nt "$bin" ]; then
  echo "run.sh: warning: crates/skyscatter-web/dist is newer than $bin; cargo build --release to serve it" >&2
fi

# bench.mjs bundles the WebGL pages itself (esbuild, about a second) before it starts.
exec node "$bench/bench.mjs" "$@"
