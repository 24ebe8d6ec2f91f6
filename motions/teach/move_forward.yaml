# A scripted teaching of move_forward on the mock (experiment E6): an operator who
# moves each slider at a steady speed until the sensor shows what they want, then
# takes a moment before pressing next.
motion: move_forward
states:
  lean_back:  {rate: -2 deg/s, until: F_foot <= 0 N, pause: 3 s}
  extend:     {rate: -4 deg/s, until: lK-p <= 51.3 deg, pause: 3 s}
  lean_fwd:   {rate: +2 deg/s, until: F_foot >= 75.8 N, pause: 3 s}
  bend_knees: {rate: +3 deg/s, until: lK-p >= 90 deg, pause: 3 s}
