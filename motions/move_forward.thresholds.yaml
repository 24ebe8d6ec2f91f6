# motions/move_forward.thresholds.yaml — the paper's thresholds, taught on the real robot
motion: move_forward
robot: musashi_olegs
source_sha256: e6a80e4e43b4cb96e2799463a4a023e5985adb44ee8cd97d55d7614160145a85
taught: {by: paper, backend: hardware, at: "2024-04-01T00:00:00Z"}
thresholds:
  lean_back:  {value: 0.0, unit: N}
  extend:     {value: 51.3, unit: deg}
  lean_fwd:   {value: 75.8, unit: N}
  bend_knees: {value: 90.0, unit: deg}
