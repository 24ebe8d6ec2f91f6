# motions/rotate_right.thresholds.yaml — the paper's thresholds, taught on the real robot
# The paper publishes no thresholds for Rotate-Right: these are rotate_left's,
# mirrored (the left foot's values on the right foot and back; lH-r kept).
motion: rotate_right
robot: musashi_olegs
source_sha256: ab432cfd09f0bae5e1e33b9139f2236a3daf856b38630e96e3686ff357fceb26
taught: {by: paper, backend: hardware, at: "2024-04-01T00:00:00Z"}
thresholds:
  lift_right:  {value: 0.0, unit: N}
  open_legs:   {value: 30.4, unit: deg}
  plant_right: {value: 1.92, unit: N}
  lift_left:   {value: 0.0, unit: N}
  close_legs:  {value: 4.0, unit: deg}
  plant_left:  {value: 5.24, unit: N}
