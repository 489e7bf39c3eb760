#!/usr/bin/env bash
# Build the web viewer into crates/skyscatter-web/dist/ (which `skyscatter view` embeds when the
# skyscatter binary is built after it): the crate for wasm32-unknown-unknown, wasm-bindgen's
# JavaScript glue, and the page from crates/skyscatter-web/www/.
#
# Installs what it needs when missing: the wasm32 target (rustup) and wasm-bindgen-cli at exactly
# the version of the wasm-bindgen crate in Cargo.lock (the two must match). The wasm build has its
# own target directory, target/wasm, so that it never invalidates the host build in target/.
set -euo pipefail
cd "$(dirname "$0")/.."

crate=crates/skyscatter-web
if ! rustup target list --installed | grep -qx wasm32-unknown-unknown; then
  rustup target add wasm32-unknown-unknown
fi

version=$(awk '/^name = "wasm-bindgen"$/ { getline; gsub(/version = |"/, ""); print; exit }' Cargo.lock)
if [ -z "$version" ]; then
  echo "build-web.sh: no wasm-bindgen in Cargo.lock; run cargo generate-lockfile" >&2
  exit 1
fi
if [ "$(wasm-bindgen --version 2>/dev/null | awk '{ print $2 }')" != "$version" ]; then
  # Without --locked: the CLI's own lock file pins crates that no longer build here.
  cargo install wasm-bindgen-cli --version "$version"
fi

CARGO_TARGET_DIR=target/wasm cargo build --release -p skyscatter-web --target wasm32-unknown-unknown

# Assemble beside dist/ and swap, so that an interrupted build never leaves half a viewer.
out=$crate/dist.tmp
rm -rf "$out"
mkdir -p "$out/pkg"
wasm-bindgen --target web --no-typescript --out-dir "$out/pkg" \
  target/wasm/wasm32-unknown-unknown/release/skyscatter_web.wasm
cp -R "$crate"/www/. "$out"/
rm -rf "$crate/dist"
mv "$out" "$crate/dist"
echo "web viewer: $crate/dist ($(du -sh "$crate/dist" | cut -f1))"
