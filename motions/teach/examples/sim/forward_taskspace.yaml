# Teaching forward_taskspace in the physics simulator (`--robot sim`): the operator of
# motions/teach/sim/move_forward.yaml, reaching the feet to 0.66 m and pulling them back
# to where they sat. The thighs rest on the seat: a sole reaching forward at its height
# lowers its thigh, and past about 0.67 m the thighs press into the seat's front and rock
# the robot back, so that the feet land late and hard and the pull slips (0.70 m: 0.11 m
# a loop; 0.64 m: 0.30 m; 0.66 m: 0.32 m).
motion: forward_taskspace
states:
  lean_back: {rate: -2 deg/s, until: F_foot <= 0 N, pause: 2 s}
  reach:     {rate: +10 cm/s, until: lfoot.x >= 0.66 m, pause: 2 s}
  lean_fwd:  {rate: +2 deg/s, until: F_foot >= 80 N, pause: 2 s}
  pull:      {rate: -5 cm/s, until: lfoot.x <= 0.42 m, pause: 2 s}
