# Teaching move_backward in the physics simulator: lean back until the feet are off the
# floor, bring them under the chair, lean forward onto them, push the chair back.
motion: move_backward
states:
  lean_back:    {rate: -2 deg/s, until: F_foot <= 0 N, pause: 2 s}
  bend_knees:   {rate: +4 deg/s, until: K-p >= 90 deg, pause: 2 s}
  lean_fwd:     {rate: +2 deg/s, until: F_foot >= 10 N, pause: 2 s}
  extend_knees: {rate: -3 deg/s, until: K-p <= 50 deg, pause: 2 s}
