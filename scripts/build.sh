#!/usr/bin/env bash
# Build everything: the skyscatter binary (release) and, where its crate exists, the web viewer.
set -euo pipefail
cd "$(dirname "$0")/.."
if [ -d crates/skyscatter-web ]; then
  scripts/build-web.sh
fi
cargo build --release
