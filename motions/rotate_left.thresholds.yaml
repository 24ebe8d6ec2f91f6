# motions/rotate_left.thresholds.yaml — the paper's thresholds, taught on the real robot
# The paper prints C_4 as "0.0 deg": a unit slip for the force F_rfoot. It is
# 0.0 N here; `sw lint` reports the slip as SW702.
motion: rotate_left
robot: musashi_olegs
source_sha256: 7f82365e0968a58b5ae9200f2388a65d8ec19b9b76dd6b374c1fa39b8945a796
taught: {by: paper, backend: hardware, at: "2024-04-01T00:00:00Z"}
thresholds:
  lift_left:   {value: 0.0, unit: N}
  open_legs:   {value: 30.4, unit: deg}
  plant_left:  {value: 1.92, unit: N}
  lift_right:  {value: 0.0, unit: N}
  close_legs:  {value: 4.0, unit: deg}
  plant_right: {value: 5.24, unit: N}
