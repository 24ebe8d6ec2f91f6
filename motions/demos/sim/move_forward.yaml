# A free demonstration of Move-Forward in the physics simulator (`sw record --robot sim
# --panel script`): the operator reads the simulated sensors, as on the real robot and as
# motions/teach/sim/move_forward.yaml does for constrained teaching: lean back until the
# feet are off the floor, reach forward with the knees, lean forward until the feet carry
# a firm load, pull the knees back in. Three repetitions at their own speeds (about 8,
# then 10, then 6 deg/s), with pauses, slowing down near the knee angles wanted; in the
# second the knees overshoot to 52 deg and come back to 55 deg within a second (part of
# the state). With the balancer on:
#   sw record --robot sim --panel script --script motions/demos/sim/move_forward.yaml --balance 5,0.3
# (motions/demos/sim/regenerate.sh records, extracts and replays it.)
init: {T-p: 0 deg, K-p: 90 deg, H-p: -90 deg, H-r: 0 deg}
moves:
  # repetition 1: about 8 deg/s
  - {move: T-p, rate: -8 deg/s, until: F_foot <= 0 N, pause: 2 s}
  - {move: K-p, rate: -8 deg/s, until: lK-p <= 58 deg}
  - {move: K-p, rate: -2 deg/s, until: lK-p <= 55 deg, pause: 1.5 s}
  - {move: T-p, rate: +8 deg/s, until: F_foot >= 80 N, pause: 2 s}
  - {move: K-p, rate: +8 deg/s, until: lK-p >= 87 deg}
  - {move: K-p, rate: +2 deg/s, until: lK-p >= 90 deg, pause: 2 s}
  # repetition 2: faster (10 deg/s); the knees overshoot to 52 deg, then back to 55
  - {move: T-p, rate: -10 deg/s, until: F_foot <= 0 N, pause: 1 s}
  - {move: K-p, rate: -10 deg/s, until: lK-p <= 52 deg, pause: 0.6 s}
  - {move: K-p, rate: +2 deg/s, until: lK-p >= 55 deg, pause: 1 s}
  - {move: T-p, rate: +10 deg/s, until: F_foot >= 80 N, pause: 1 s}
  - {move: K-p, rate: +10 deg/s, until: lK-p >= 86 deg}
  - {move: K-p, rate: +2 deg/s, until: lK-p >= 90 deg, pause: 1 s}
  # repetition 3: slower (6 deg/s), longer pauses
  - {move: T-p, rate: -6 deg/s, until: F_foot <= 0 N, pause: 3 s}
  - {move: K-p, rate: -6 deg/s, until: lK-p <= 58 deg}
  - {move: K-p, rate: -2 deg/s, until: lK-p <= 55 deg, pause: 3 s}
  - {move: T-p, rate: +6 deg/s, until: F_foot >= 80 N, pause: 3 s}
  - {move: K-p, rate: +6 deg/s, until: lK-p >= 87 deg}
  - {move: K-p, rate: +2 deg/s, until: lK-p >= 90 deg, pause: 3 s}
