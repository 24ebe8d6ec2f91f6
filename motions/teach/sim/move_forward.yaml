# Teaching move_forward in the physics simulator (`--robot sim`): lean back until the
# feet are off the floor, reach forward, lean forward until the feet carry a firm load,
# pull the knees back in. The operator reads the simulated sensors as on the real robot.
motion: move_forward
states:
  lean_back:  {rate: -2 deg/s, until: F_foot <= 0 N, pause: 2 s}
  extend:     {rate: -4 deg/s, until: lK-p <= 55 deg, pause: 2 s}
  lean_fwd:   {rate: +2 deg/s, until: F_foot >= 80 N, pause: 2 s}
  bend_knees: {rate: +3 deg/s, until: lK-p >= 90 deg, pause: 2 s}
