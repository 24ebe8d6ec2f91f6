# motions/move_backward.thresholds.yaml — the paper's thresholds, taught on the real robot
motion: move_backward
robot: musashi_olegs
source_sha256: 507301fd8a38d1a6415c3e3bde61379527b58eaea889eb1515b7c07a5f262bf9
taught: {by: paper, backend: hardware, at: "2024-04-01T00:00:00Z"}
thresholds:
  lean_back:    {value: 0.0, unit: N}
  bend_knees:   {value: 90.0, unit: deg}
  lean_fwd:     {value: 6.3, unit: N}
  extend_knees: {value: 46.8, unit: deg}
