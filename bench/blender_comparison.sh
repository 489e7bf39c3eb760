#!/usr/bin/env bash
# Wall-time comparison on one machine: Blender's Nishita sky (Cycles, CPU) vs
# skyscatter, both rendering a 2048x1024 equirectangular sky (sun at 10 deg) to EXR.
# Whole-process wall time is measured for both (start-up included), because that
# is what a user waits for.
#
# Usage: bench/blender_comparison.sh [--blender-only]
# Env:   SKYSCATTER_BIN (default target/release/skyscatter), BLENDER_BIN (default blender),
#        RUNS (default 3)
set -euo pipefail

cd "$(dirname "$0")/.."   # relative defaults are relative to the repository root
RUNS=${RUNS:-3}
BLENDER_BIN=${BLENDER_BIN:-blender}
SKYSCATTER_BIN=${SKYSCATTER_BIN:-target/release/skyscatter}
BLENDER_ONLY=0
[[ "${1:-}" == "--blender-only" ]] && BLENDER_ONLY=1

if ! command -v "$BLENDER_BIN" >/dev/null 2>&1; then
    echo "error: blender not found ('$BLENDER_BIN'); install it with: apt-get install blender" >&2
    exit 1
fi
if [[ ! -x "$SKYSCATTER_BIN" ]]; then
    if (( BLENDER_ONLY )); then
        echo "note: skyscatter binary '$SKYSCATTER_BIN' missing; timing blender only" >&2
    else
        echo "error: skyscatter binary '$SKYSCATTER_BIN' not found; build it with: cargo build --release" >&2
        echo "       (or set SKYSCATTER_BIN, or pass --blender-only)" >&2
        exit 1
    fi
fi
[[ -x "$SKYSCATTER_BIN" ]] || BLENDER_ONLY=1

TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT

# Runs "$@" with output to $TMP/log, fails loudly if the command or its EXR fails,
# prints the elapsed wall seconds.
timed() {
    local out=$1; shift
    rm -f "$out"
    local t0 t1
    t0=$(date +%s.%N)
    if ! "$@" >"$TMP/log" 2>&1; then
        echo "error: command failed: $*" >&2; tail -20 "$TMP/log" >&2; exit 1
    fi
    t1=$(date +%s.%N)
    [[ -s "$out" ]] || { echo "error: $out not written by: $*" >&2; exit 1; }
    awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.3f", b - a }'
}

median() { printf '%s\n' "$@" | sort -g | awk '{ v[NR] = $1 } END { print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }

echo "blender:    $("$BLENDER_BIN" --version 2>/dev/null | head -1)"
(( BLENDER_ONLY )) || echo "skyscatter: $SKYSCATTER_BIN"
echo "machine:    $(nproc) cores, $(uname -m)"
echo

B=(); S=()
printf '%-8s %12s %14s\n' run blender_s skyscatter_s
# Alternate the two so drifting machine load affects both equally.
for ((i = 1; i <= RUNS; i++)); do
    b=$(timed "$TMP/blender.exr" "$BLENDER_BIN" -b --factory-startup \
        --python bench/blender_nishita_sky.py -- "$TMP/blender.exr")
    B+=("$b")
    s=-
    if (( ! BLENDER_ONLY )); then
        s=$(timed "$TMP/skyscatter.exr" "$SKYSCATTER_BIN" render --preset earth --camera equirect \
            --width 2048 --height 1024 --sun-elevation 10 -o "$TMP/skyscatter.exr" --quiet --json)
        S+=("$s")
    fi
    printf '%-8s %12s %14s\n' "$i" "$b" "$s"
done

mb=$(median "${B[@]}")
ms=-; ratio=-
if (( ! BLENDER_ONLY )); then
    ms=$(median "${S[@]}")
    ratio=$(awk -v s="$ms" -v b="$mb" 'BEGIN { printf "%.3f", s / b }')
fi
printf '%-8s %12s %14s\n' median "$mb" "$ms"
echo
echo "ratio skyscatter/blender (median wall time): $ratio"
