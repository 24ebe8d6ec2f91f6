# motions/move_backward.thresholds.yaml — the paper's thresholds, taught on the real robot
motion: move_backward
robot: musashi_olegs
source_sha256: 296582173104f388c98ffadf25e3a17bd7b123f472fb2c02aa97b086c7d317e9
taught: {by: paper, backend: hardware, at: "2024-04-01T00:00:00Z"}
thresholds:
  lean_back:    {value: 0.0, unit: N}
  bend_knees:   {value: 90.0, unit: deg}
  lean_fwd:     {value: 6.3, unit: N}
  extend_knees: {value: 46.8, unit: deg}
