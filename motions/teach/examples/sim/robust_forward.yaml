# Teaching robust_forward in the physics simulator (`--robot sim`): the operator of
# motions/teach/sim/move_forward.yaml, who takes the feet as off below 2 N, as on the mock.
motion: robust_forward
states:
  lean_back:  {rate: -2 deg/s, until: F_foot <= 2 N, pause: 2 s}
  extend:     {rate: -4 deg/s, until: lK-p <= 55 deg, pause: 2 s}
  lean_fwd:   {rate: +2 deg/s, until: F_foot >= 80 N, pause: 2 s}
  bend_knees: {rate: +3 deg/s, until: lK-p >= 90 deg, pause: 2 s}
