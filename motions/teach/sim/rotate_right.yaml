# Teaching rotate_right in the physics simulator: lift a foot, open or close the legs
# with the other foot planted, put the foot down.
motion: rotate_right
states:
  lift_right:   {rate: -4 deg/s, until: F_rfoot <= 0 N, pause: 2 s}
  open_legs:   {rate: +4 deg/s, until: lH-r >= 30 deg, pause: 2 s}
  plant_right:  {rate: +4 deg/s, until: F_rfoot >= 5 N, pause: 2 s}
  lift_left:  {rate: -4 deg/s, until: F_lfoot <= 0 N, pause: 2 s}
  close_legs:  {rate: -4 deg/s, until: lH-r <= 4 deg, pause: 2 s}
  plant_left: {rate: +4 deg/s, until: F_lfoot >= 5 N, pause: 2 s}
