#!/bin/sh
# Regenerate motions/demos/sim/move_forward.sw, its thresholds and its report from the
# scripted free demonstration beside it, recorded in the physics simulator; then replay
# it 3 loops beside the constrained-taught program. Run from the repository's top:
#   sh motions/demos/sim/regenerate.sh
set -e
here=motions/demos/sim
mkdir -p runs
sw record --robot sim --panel script --script "$here/move_forward.yaml" --balance 5,0.3 \
    --log runs/demo-sim-move_forward.jsonl
sw extract runs/demo-sim-move_forward.jsonl --out "$here/move_forward.sw" \
    --report "$here/move_forward.report.txt"
sw lint "$here/move_forward.sw"
sw fmt --check "$here/move_forward.sw"
echo "extracted:    $(sw run "$here/move_forward.sw" --robot sim --loops 3 --json --no-mcap \
    --log runs/demo-sim-move_forward-replay.jsonl | grep '"x"')"
echo "constrained:  $(sw run motions/move_forward.sw --robot sim --thresholds motions/sim \
    --loops 3 --json --no-mcap --log runs/demo-sim-move_forward-constrained.jsonl | grep '"x"')"
