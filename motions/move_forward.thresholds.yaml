# motions/move_forward.thresholds.yaml — the paper's thresholds, taught on the real robot
motion: move_forward
robot: musashi_olegs
source_sha256: d7e41e15f015efc8ff74fd1e9700e5821a08075d4201ff3111fbb47a045efe89
taught: {by: paper, backend: hardware, at: "2024-04-01T00:00:00Z"}
thresholds:
  lean_back:  {value: 0.0, unit: N}
  extend:     {value: 51.3, unit: deg}
  lean_fwd:   {value: 75.8, unit: N}
  bend_knees: {value: 90.0, unit: deg}
