#!/usr/bin/env bash
# Run `skyscatter bench --gpu --json` on a machine with an NVIDIA GPU, in one call.
#
# Builds the release binary, makes sure a Vulkan loader and the NVIDIA ICD are found, prints the
# adapter and writes the JSON to target/gpu-bench.json (and stdout).
#
# Usage: scripts/gpu-bench.sh [--frames N]
# Where the machine has no system Vulkan loader, put libvulkan1's .deb (Debian/Ubuntu amd64) in
# .gl/ at the repository root and the script unpacks it first.
set -euo pipefail
cd "$(dirname "$0")/.."

if ! ldconfig -p 2>/dev/null | grep -q libvulkan.so.1; then
    if compgen -G ".gl/*.deb" >/dev/null; then
        for f in .gl/*.deb; do dpkg -x "$f" /; done
        ldconfig
    else
        echo "gpu-bench: no Vulkan loader (libvulkan.so.1); install libvulkan1 or put its .deb in .gl/" >&2
        exit 1
    fi
fi

# The NVIDIA ICD: the driver's own manifest where the usual search path lacks it (containers
# often mount it under /usr/local/nvidia or /etc/vulkan).
if [ -z "${VK_ICD_FILENAMES:-}${VK_DRIVER_FILES:-}" ]; then
    for icd in /usr/share/vulkan/icd.d/nvidia_icd.json /etc/vulkan/icd.d/nvidia_icd.json \
               /usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json; do
        if [ -f "$icd" ]; then
            export VK_DRIVER_FILES="$icd" VK_ICD_FILENAMES="$icd"
            break
        fi
    done
fi

cargo build --release -p skyscatter-cli
mkdir -p target
./target/release/skyscatter bench --gpu --json "$@" | tee target/gpu-bench.json
