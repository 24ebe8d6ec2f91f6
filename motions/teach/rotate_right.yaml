# A scripted teaching of rotate_right on the mock: lift a foot, open or close the legs
# with the other foot planted, put the foot down, as an operator at the panel would.
motion: rotate_right
states:
  lift_right:  {rate: -4 deg/s, until: F_rfoot <= 0 N, pause: 2 s}
  open_legs:   {rate: +4 deg/s, until: lH-r >= 30.4 deg, pause: 2 s}
  plant_right: {rate: +4 deg/s, until: F_rfoot >= 1.92 N, pause: 2 s}
  lift_left:   {rate: -4 deg/s, until: F_lfoot <= 0 N, pause: 2 s}
  close_legs:  {rate: -4 deg/s, until: lH-r <= 4 deg, pause: 2 s}
  plant_left:  {rate: +4 deg/s, until: F_lfoot >= 5.24 N, pause: 2 s}
