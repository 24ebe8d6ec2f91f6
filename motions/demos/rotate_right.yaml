# A free demonstration of Rotate-Right on the mock (`sw record --panel script`), three
# times: lift the right foot (its hip pitch up until its loadcell reads nothing), open the
# legs (hip roll), plant the right foot until it just carries a load, lift the left foot,
# close the legs (the seat swivels about the planted right foot), plant the left foot.
# Rotate-Left's demonstration mirrored (l and r swapped; the legs' angle still read on lH-r).
# Each repetition at its own speed: a foot is lifted in one quick move (10, 8, then
# 6 deg/s) and put down quickly in the first two (10 deg/s, the pace of the paper's program:
# on the mock the foot then takes more than the small load wanted, which turns the seat
# further) and carefully in the third (0.25 deg/s) until its loadcell reads the
# small load wanted (1.92 N, 5.24 N: a tick's change must be small beside them); the legs
# open and close at about 6, 9, then 4 deg/s, slowing to 1 deg/s near the angle wanted (a
# fast move then a slow one `until` it, with no pause between: one state), with pauses
# between moves. In the second repetition the legs close past 4 deg, to 2 deg, and are
# opened back to 4 deg within a second (an overshoot corrected: part of the state). With
# the balancer on, with the rotations' small integral gain:
#   sw record --panel script --script motions/demos/rotate_right.yaml --seed 4 --balance 5,0.03
init: {T-p: 0 deg, K-p: 90 deg, H-p: -90 deg, H-r: 0 deg}
moves:
  # repetition 1: the legs at 6 deg/s, the feet up at 10 and down at 10 deg/s
  - {move: rH-p, rate: -10 deg/s, until: F_rfoot <= 0 N, pause: 1 s}
  - {move: H-r, rate: +6 deg/s, until: lH-r >= 27 deg}
  - {move: H-r, rate: +1 deg/s, until: lH-r >= 30.4 deg, pause: 1 s}
  - {move: rH-p, rate: +10 deg/s, until: F_rfoot >= 1.92 N, pause: 1 s}
  - {move: lH-p, rate: -10 deg/s, until: F_lfoot <= 0 N, pause: 1 s}
  - {move: H-r, rate: -6 deg/s, until: lH-r <= 7 deg}
  - {move: H-r, rate: -1 deg/s, until: lH-r <= 4 deg, pause: 1 s}
  - {move: lH-p, rate: +10 deg/s, until: F_lfoot >= 5.24 N, pause: 1 s}
  # repetition 2: the legs at 9 deg/s, the feet up at 8 and down at 10 deg/s; the legs close past 4 deg and back
  - {move: rH-p, rate: -8 deg/s, until: F_rfoot <= 0 N, pause: 2 s}
  - {move: H-r, rate: +9 deg/s, until: lH-r >= 27 deg}
  - {move: H-r, rate: +1 deg/s, until: lH-r >= 30.4 deg, pause: 2 s}
  - {move: rH-p, rate: +10 deg/s, until: F_rfoot >= 1.92 N, pause: 2 s}
  - {move: lH-p, rate: -8 deg/s, until: F_lfoot <= 0 N, pause: 2 s}
  - {move: H-r, rate: -9 deg/s, until: lH-r <= 2 deg, pause: 0.6 s}
  - {move: H-r, rate: +1 deg/s, until: lH-r >= 4 deg, pause: 2 s}
  - {move: lH-p, rate: +10 deg/s, until: F_lfoot >= 5.24 N, pause: 2 s}
  # repetition 3: the legs at 4 deg/s, the feet up at 6 and down at 0.25 deg/s
  - {move: rH-p, rate: -6 deg/s, until: F_rfoot <= 0 N, pause: 3 s}
  - {move: H-r, rate: +4 deg/s, until: lH-r >= 27 deg}
  - {move: H-r, rate: +1 deg/s, until: lH-r >= 30.4 deg, pause: 3 s}
  - {move: rH-p, rate: +0.25 deg/s, until: F_rfoot >= 1.92 N, pause: 3 s}
  - {move: lH-p, rate: -6 deg/s, until: F_lfoot <= 0 N, pause: 3 s}
  - {move: H-r, rate: -4 deg/s, until: lH-r <= 7 deg}
  - {move: H-r, rate: -1 deg/s, until: lH-r <= 4 deg, pause: 3 s}
  - {move: lH-p, rate: +0.25 deg/s, until: F_lfoot >= 5.24 N, pause: 3 s}
