# Teaching robust_forward on the mock (`sw teach ... --panel script`): the operator of
# motions/teach/move_forward.yaml, who knows the loadcells' noise (0.4 N on F_foot with
# the feet in the air): the feet count as off below 2 N, not at exactly 0 N. The knees
# are moved at speeds that land on the paper's 51 and 90 deg, so that the two motions
# differ in their force exits alone.
motion: robust_forward
states:
  lean_back:  {rate: -2 deg/s, until: F_foot <= 2 N, pause: 3 s}
  extend:     {rate: -3 deg/s, until: lK-p <= 51.3 deg, pause: 3 s}
  lean_fwd:   {rate: +2 deg/s, until: F_foot >= 75.8 N, pause: 3 s}
  bend_knees: {rate: +5 deg/s, until: lK-p >= 90 deg, pause: 3 s}
