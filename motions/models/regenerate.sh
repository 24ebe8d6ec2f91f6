#!/bin/sh
# Rebuilds the shipped motion models, motions/models/<backend>.yaml, which `sw plan` and
# `sw go` use by default: each of the paper's four motions swept over its magnitude
# parameter (sw sweep, 3 loops a value, the mock's noise seeded), then learned (sw model).
# The simulator's loops use the simulator's taught thresholds (motions/sim).
# Usage, from the repository's top: sh motions/models/regenerate.sh [mock|sim ...]
set -eu
SW=${SW:-.venv/bin/sw}
backends=${*:-mock sim}
for backend in $backends; do
    out=runs/models/$backend
    rm -rf "$out"
    if [ "$backend" = sim ]; then extra="--robot sim --thresholds motions/sim"; else extra="--seed 1"; fi
    # shellcheck disable=SC2086  # $extra is several flags
    $SW sweep motions/move_forward.sw --param shorten=0..33:3deg --loops 3 $extra --out "$out/move_forward"
    $SW sweep motions/move_backward.sw --param shorten=0..36:3deg --loops 3 $extra --out "$out/move_backward"
    $SW sweep motions/rotate_left.sw --param narrow=0..26:2deg --loops 3 $extra --out "$out/rotate_left"
    $SW sweep motions/rotate_right.sw --param narrow=0..26:2deg --loops 3 $extra --out "$out/rotate_right"
    $SW model "$out"/*/*.jsonl --out "motions/models/$backend.yaml"
done
