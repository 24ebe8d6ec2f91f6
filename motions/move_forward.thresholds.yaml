# motions/move_forward.thresholds.yaml — the paper's thresholds, taught on the real robot
motion: move_forward
robot: musashi_olegs
source_sha256: 5e634653db2aa29979a969c75b6fe0c9057e6317d45b0b4382fd711d3cb60211
taught: {by: paper, backend: hardware, at: "2024-04-01T00:00:00Z"}
thresholds:
  lean_back:  {value: 0.0, unit: N}
  extend:     {value: 51.3, unit: deg}
  lean_fwd:   {value: 75.8, unit: N}
  bend_knees: {value: 90.0, unit: deg}
