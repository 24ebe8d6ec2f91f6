# Teaching forward_taskspace in the physics simulator (`--robot sim`): the operator of
# motions/teach/sim/move_forward.yaml, reaching the feet to 0.70 m and pulling them back
# to where they sat.
motion: forward_taskspace
states:
  lean_back: {rate: -2 deg/s, until: F_foot <= 0 N, pause: 2 s}
  reach:     {rate: +10 cm/s, until: lfoot.x >= 0.70 m, pause: 2 s}
  lean_fwd:  {rate: +2 deg/s, until: F_foot >= 80 N, pause: 2 s}
  pull:      {rate: -5 cm/s, until: lfoot.x <= 0.42 m, pause: 2 s}
