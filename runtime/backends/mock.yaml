# Parameters of the mock robot (runtime/backends/mock.py): a quasi-static model of the seated
# robot on a caster chair. Calibrated so that the paper's motions with the paper's
# thresholds reproduce experiments E1-E5 and E7 (docs/experiments.md); see
# tests/test_experiments.py. Units: deg, N, m, raw (normalised FSR sums).

feet:
  load_n: 40.0              # both feet together, torso upright, knees at knee_ref_deg
  lean_n_per_deg: 3.0       # leaning the torso forward (T-p > 0) loads the feet
  knee_ref_deg: 90.0        # shank vertical
  knee_n_per_deg: 0.10      # extending a knee swings its foot forward and up: less load
  thigh_level_deg: -90.0    # hip pitch with the thigh horizontal
  lift_range_deg: 8.0       # raising a thigh this far above level takes its foot off the floor
  press_n_per_deg: 2.5      # a thigh pushed down past level presses its foot (the lift range's 20 N / 8 deg)
  press_max_n: 40.0         # ... until that side of the pelvis lifts off the seat
  shank_m: 0.32             # knee to ankle: how far a foot moves as the knee turns

traction:                   # how much of a foot's travel moves the chair (per foot)
  pull:                     # knee flexing: the foot pulls the chair forward by friction alone
    min_load_n: 22.5
    band_n: 12.5            # grip rises from 0 at min_load_n to full at min_load_n + band_n
  push:                     # knee extending: the shank wedges the foot against the floor
    min_load_n: 0.0
    band_n: 6.0
  swivel:                   # a planted foot turning the swivel seat
    min_load_n: 0.0
    band_n: 5.0
swivel_deg_per_deg: 0.41    # seat yaw per degree of a planted leg's hip roll

buttocks:
  side_raw: 2.0             # each side's FSR sum, seated upright, feet unloaded
  unload_raw_per_n: 0.005   # weight the feet carry leaves the buttocks (each side)
  roll_raw_per_deg: 0.05    # torso roll (T-r > 0 raises the left side) moves weight right
  foot_asym_raw_per_n: 0.01 # a foot off the floor leaves its leg's weight on that buttock
  fall_limit_raw: 1.7       # |F_lhip - F_rhip| beyond this: the robot falls off the chair

drift:                      # the body creeps sideways on the seat as the chair travels
  raw_per_m: 1.75           # imbalance gained per metre of travel, torso roll at 0
  roll_correction_raw_per_m_per_deg: 0.35   # a rolled torso walks the body back

noise:                      # Gaussian sensor noise (std), only with a seed
  N: 0.5
  raw: 0.005
