#!/usr/bin/env bash
# Install what the tests need on a fresh Debian machine, then run every test.
#   - mesa-vulkan-drivers: software Vulkan (lavapipe) for the GPU tests;
#   - the wasm32 target, wasm-bindgen-cli and chromium: the web viewer and its browser tests;
#   - the aarch64-apple-darwin and x86_64-pc-windows-msvc targets: the Metal and DX12 check;
#   - python3 with venv: the Python package, built and tested in its own target/venv.
set -euo pipefail
cd "$(dirname "$0")/.."

need_apt=()
[ -e /usr/share/vulkan/icd.d/lvp_icd.x86_64.json ] || need_apt+=(mesa-vulkan-drivers libvulkan1)
if [ -d crates/skyscatter-web ]; then
  command -v chromium >/dev/null || need_apt+=(chromium)
fi
# Debian's own python3 creates virtual environments only with python3-venv.
if [ -d crates/skyscatter-py ] && ! python3 -c 'import ensurepip, venv' 2>/dev/null; then
  need_apt+=(python3 python3-venv)
fi
if [ ${#need_apt[@]} -gt 0 ]; then
  echo "installing: ${need_apt[*]}"
  if [ "$(id -u)" = 0 ]; then SUDO=""; else SUDO="sudo"; fi
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${need_apt[@]}" >/dev/null
fi

# The web viewer's wasm build, when the crate exists (scripts/build-web.sh installs its tools).
if [ -d crates/skyscatter-web ]; then
  scripts/build-web.sh
fi

# --locked: the build the README's `cargo install --locked` makes, from the committed Cargo.lock.
cargo test --release --locked --workspace

# An installed binary carries what it needs: validate from an empty folder with no flag. The
# binary is the one the CLI's tests just ran, copied where `cargo install --root target/install`
# would put it: `cargo install` itself would build the wgpu stack a second time, because the
# tests' dev-dependencies enable features (naga's MSL writer, bitflags' std) the install lacks.
mkdir -p target/install/bin
cp target/release/skyscatter target/install/bin/skyscatter
(cd "$(mktemp -d)" && "$OLDPWD/target/install/bin/skyscatter" validate --modes lut --quiet | tail -3)

# The Python package, installed as a user installs it (pip with the maturin backend; the
# versions pinned in requirements-dev.txt) into target/venv, then its pytest suite, which
# compares it with the binary just installed. After the build above most of its Rust is built.
if [ -d crates/skyscatter-py ]; then
  python_start=$SECONDS
  [ -x target/venv/bin/python ] || python3 -m venv target/venv
  pip=(target/venv/bin/python -m pip --quiet --disable-pip-version-check)
  "${pip[@]}" install -r crates/skyscatter-py/requirements-dev.txt
  # --no-build-isolation: build with the pinned maturin just installed (its command on PATH)
  # rather than download one into a throw-away environment.
  PATH="$PWD/target/venv/bin:$PATH" "${pip[@]}" install --no-build-isolation --force-reinstall --no-deps \
    ./crates/skyscatter-py
  SKYSCATTER_CLI="$PWD/target/install/bin/skyscatter" target/venv/bin/python -m pytest -q -p no:cacheprovider \
    crates/skyscatter-py/tests
  echo "Python package: environment, build and tests in $((SECONDS - python_start)) s"
fi

# Every platform's GPU backend: the GPU crate and the CLI type-check for macOS (Metal) and
# Windows (DX12). Linking needs those platforms' linkers, which a Linux machine lacks; the
# shaders' translation to MSL and HLSL is checked by crates/skyscatter-gpu/tests/shaders.rs.
for target in aarch64-apple-darwin x86_64-pc-windows-msvc; do
  rustup target list --installed | grep -qx "$target" || rustup target add "$target"
  cargo check --quiet --target "$target" -p skyscatter-gpu -p skyscatter-cli
  echo "cargo check --target $target: ok"
done
if [ -d crates/skyscatter-web/tests ]; then
  (cd crates/skyscatter-web/tests && npm ci --no-audit --no-fund --silent && node --test)
fi
