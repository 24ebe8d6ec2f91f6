# A free demonstration of Move-Backward on the mock (`sw record --panel script`), three
# times: lean back until the feet are light, bend the knees to bring the feet under the
# chair, lean forward until the feet just carry a load, extend the knees to push the chair
# back. The knees start extended (47 deg), so the first repetition bends them as the
# others do. Each repetition at its own speed (about 6 deg/s, then 9, then 4), with pauses;
# near each wanted value the operator slows down (1 deg/s) to stop on it, a fast then a
# slow move `until` the reading with no pause between (one state). The lean forward is a
# short quick move (10 deg/s, the pace of the paper's program: on the mock the feet then
# take more than the light 6.3 N wanted, and push the chair further) in the first two
# repetitions, and careful in the third (0.25 deg/s until the feet read 6.3 N), which
# fixes that small threshold. In the second repetition the knees overshoot to 44 deg and are moved back
# to 46.8 deg within a second (part of the state). With the balancer on:
#   sw record --panel script --script motions/demos/move_backward.yaml --seed 2 --balance 5,0.3
init: {T-p: 0 deg, K-p: 47 deg, H-p: -90 deg, H-r: 0 deg}
moves:
  # repetition 1: about 6 deg/s
  - {move: T-p, rate: -6 deg/s, until: F_foot <= 10 N}
  - {move: T-p, rate: -1 deg/s, until: F_foot <= 0 N, pause: 2 s}
  - {move: K-p, rate: +6 deg/s, until: K-p >= 86 deg}
  - {move: K-p, rate: +1 deg/s, until: K-p >= 90 deg, pause: 1.5 s}
  - {move: T-p, rate: +10 deg/s, until: F_foot >= 6.3 N, pause: 2 s}
  - {move: K-p, rate: -6 deg/s, until: K-p <= 51 deg}
  - {move: K-p, rate: -1 deg/s, until: K-p <= 46.8 deg, pause: 2 s}
  # repetition 2: faster (9 deg/s); the knees overshoot to 44 deg, then back to 46.8
  - {move: T-p, rate: -9 deg/s, until: F_foot <= 12 N}
  - {move: T-p, rate: -1 deg/s, until: F_foot <= 0 N, pause: 1 s}
  - {move: K-p, rate: +9 deg/s, until: K-p >= 85 deg}
  - {move: K-p, rate: +1 deg/s, until: K-p >= 90 deg, pause: 1 s}
  - {move: T-p, rate: +10 deg/s, until: F_foot >= 6.3 N, pause: 1 s}
  - {move: K-p, rate: -9 deg/s, until: K-p <= 44 deg, pause: 0.6 s}
  - {move: K-p, rate: +1 deg/s, until: K-p >= 46.8 deg, pause: 1 s}
  # repetition 3: slower (4 deg/s), longer pauses
  - {move: T-p, rate: -4 deg/s, until: F_foot <= 8 N}
  - {move: T-p, rate: -1 deg/s, until: F_foot <= 0 N, pause: 3 s}
  - {move: K-p, rate: +4 deg/s, until: K-p >= 87 deg}
  - {move: K-p, rate: +1 deg/s, until: K-p >= 90 deg, pause: 3 s}
  - {move: T-p, rate: +0.25 deg/s, until: F_foot >= 6.3 N, pause: 3 s}
  - {move: K-p, rate: -4 deg/s, until: K-p <= 50 deg}
  - {move: K-p, rate: -1 deg/s, until: K-p <= 46.8 deg, pause: 3 s}
