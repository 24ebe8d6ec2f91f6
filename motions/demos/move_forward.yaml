# A free demonstration of Move-Forward on the mock (`sw record --panel script`), as an
# operator at the panel does it, three times: lean back until the feet are light, extend
# the knees, lean forward until the feet carry the load, bend the knees to pull the chair.
# Each repetition at its own speed (the first at about 6 deg/s, the second faster, the
# third slower), with pauses between moves, and near each wanted value the operator slows
# down to 1 deg/s to stop on it (a fast move then a slow one `until` the reading, with no
# pause between them: one state). In the second repetition the knees overshoot to 48 deg
# and are moved back to 51.3 deg (an overshoot corrected within a second: part of the
# state). Recorded with the balancer on, as the motion runs it:
#   sw record --panel script --script motions/demos/move_forward.yaml --seed 1 --balance 5,0.3
init: {T-p: 0 deg, K-p: 90 deg, H-p: -90 deg, H-r: 0 deg}
moves:
  # repetition 1: about 6 deg/s
  - {move: T-p, rate: -6 deg/s, until: F_foot <= 10 N}
  - {move: T-p, rate: -1 deg/s, until: F_foot <= 0 N, pause: 2 s}
  - {move: K-p, rate: -6 deg/s, until: lK-p <= 55 deg}
  - {move: K-p, rate: -1 deg/s, until: lK-p <= 51.3 deg, pause: 1.5 s}
  - {move: T-p, rate: +6 deg/s, until: F_foot >= 65 N}
  - {move: T-p, rate: +1 deg/s, until: F_foot >= 75.8 N, pause: 2 s}
  - {move: K-p, rate: +6 deg/s, until: lK-p >= 86 deg}
  - {move: K-p, rate: +1 deg/s, until: lK-p >= 90 deg, pause: 2 s}
  # repetition 2: faster (9 deg/s), and the knees overshoot: 48 deg, then back to 51.3
  - {move: T-p, rate: -9 deg/s, until: F_foot <= 12 N}
  - {move: T-p, rate: -1 deg/s, until: F_foot <= 0 N, pause: 1 s}
  - {move: K-p, rate: -9 deg/s, until: lK-p <= 48 deg, pause: 0.6 s}
  - {move: K-p, rate: +1 deg/s, until: lK-p >= 51.3 deg, pause: 1 s}
  - {move: T-p, rate: +9 deg/s, until: F_foot >= 62 N}
  - {move: T-p, rate: +1 deg/s, until: F_foot >= 75.8 N, pause: 1 s}
  - {move: K-p, rate: +9 deg/s, until: lK-p >= 85 deg}
  - {move: K-p, rate: +1 deg/s, until: lK-p >= 90 deg, pause: 1 s}
  # repetition 3: slower (4 deg/s), longer pauses
  - {move: T-p, rate: -4 deg/s, until: F_foot <= 8 N}
  - {move: T-p, rate: -1 deg/s, until: F_foot <= 0 N, pause: 3 s}
  - {move: K-p, rate: -4 deg/s, until: lK-p <= 54 deg}
  - {move: K-p, rate: -1 deg/s, until: lK-p <= 51.3 deg, pause: 3 s}
  - {move: T-p, rate: +4 deg/s, until: F_foot >= 68 N}
  - {move: T-p, rate: +1 deg/s, until: F_foot >= 75.8 N, pause: 3 s}
  - {move: K-p, rate: +4 deg/s, until: lK-p >= 87 deg}
  - {move: K-p, rate: +1 deg/s, until: lK-p >= 90 deg, pause: 3 s}
