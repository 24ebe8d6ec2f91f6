# Teaching forward_taskspace on the mock (`sw teach ... --panel script`): the operator of
# motions/teach/move_forward.yaml, who reaches the feet 28 cm forward (to 0.70 m from the
# seat's centre, as far as the paper's 51 deg knee takes them) and pulls them back to
# where they sat.
motion: forward_taskspace
states:
  lean_back: {rate: -2 deg/s, until: F_foot <= 0 N, pause: 3 s}
  reach:     {rate: +10 cm/s, until: lfoot.x >= 0.70 m, pause: 3 s}
  lean_fwd:  {rate: +2 deg/s, until: F_foot >= 75.8 N, pause: 3 s}
  pull:      {rate: -5 cm/s, until: lfoot.x <= 0.42 m, pause: 3 s}
