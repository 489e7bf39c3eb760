#!/usr/bin/env bash
# Render the README's preset pictures with the tool itself.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -q
bin=target/release/skyscatter
for p in $($bin presets | awk '{print $1}'); do
  [ "$p" = solar-eclipse ] && continue # an equirect panorama, 2:1 (below)
  $bin render --preset "$p" --width 480 --height 270 --quiet -o "docs/presets/$p.png"
done
$bin render --preset solar-eclipse --width 960 --height 480 --quiet -o docs/presets/solar-eclipse.png
$bin render --preset earth --camera equirect --width 512 --sun-elevation 25 --quiet -o docs/presets/earth-equirect.png
$bin render --preset earth --camera fisheye --width 320 --height 320 --view-elevation 90 --sun-elevation 30 --quiet -o docs/presets/earth-fisheye.png
$bin render --preset earth --spectral 24 --sun-elevation 30 --width 480 --height 270 --quiet -o docs/presets/earth-spectral.png
$bin render --preset binary-sunset --spectral 24 --width 480 --height 270 --quiet -o docs/presets/binary-sunset-spectral.png
$bin render --preset earth-moonlit --camera fisheye --width 320 --height 320 --view-elevation 90 --quiet -o docs/presets/earth-moonlit-fisheye.png
$bin render --preset earth --multiple-scattering reference --sun-elevation 30 --width 240 --height 135 --quiet -o docs/presets/earth-reference-mode.png
# GPU pictures (needs a Vulkan driver; lavapipe is enough).
for p in earth earth-orbit lunar-eclipse mars; do
  $bin render --gpu --preset "$p" --width 480 --height 270 --quiet -o "docs/gpu/$p.png"
done
# A scene lit by its sky: the GPU environment, the sun's beam and the aerial perspective.
cargo run --release -q -p skyscatter-gpu --example lit_scene -- docs/lit-scene.png 25
cargo run --release -q -p skyscatter-gpu --example lit_scene -- docs/lit-scene-low-sun.png 4
# The web viewer as a user sees it (headless chromium, software WebGPU; needs scripts/build-web.sh
# before the cargo build above, and the browser tests' npm packages).
(cd crates/skyscatter-web/tests && npm ci --no-audit --no-fund --silent)
node crates/skyscatter-web/tests/screenshot.mjs docs/web-viewer.png
