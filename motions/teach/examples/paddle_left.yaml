# Teaching paddle_left on the mock (`sw teach ... --panel script`): only `plant` has a
# taught value; the other states run by themselves. The operator pushes the extended
# leg's thigh down until its foot is planted firmly: 45 N, about twice what the foot
# carries at level thigh (19 N), so that it stays planted through `pull`, which raises
# the thigh 14 deg as it bends the knee.
motion: paddle_left
states:
  plant: {rate: +2 deg/s, until: F_lfoot >= 45 N, pause: 1 s}
