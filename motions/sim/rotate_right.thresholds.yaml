motion: rotate_right
robot: musashi_olegs
source_sha256: 00cd6e5f1e40ab236fbb54af74842d6246e51639d2f997f7a633f5b0e7906efe
taught: {by: script motions/teach/sim/rotate_right.yaml, backend: sim, at: '2026-12-15T16:12:49+00:00'}
thresholds:
  lift_right:
    value: 0.0
    unit: N
    u: -90.8
    tick: 13
    time_s: 2.6
    sensors: {F_lfoot: 72.999038, F_rfoot: 0.0, F_lhip: 1.328149, F_rhip: 0.369063}
  open_legs:
    value: 30.4
    unit: deg
    u: 30.4
    tick: 64
    time_s: 12.8
    sensors: {F_lfoot: 54.958015, F_rfoot: 9.518996, F_lhip: 0.545009, F_rhip: 1.22048}
  plant_right:
    value: 9.780105
    unit: N
    u: -90.8
    tick: 76
    time_s: 15.2
    sensors: {F_lfoot: 54.396787, F_rfoot: 9.780105, F_lhip: 0.556018, F_rhip: 1.213743}
  lift_left:
    value: 0.0
    unit: N
    u: -92.4
    tick: 92
    time_s: 18.4
    sensors: {F_lfoot: 0.0, F_rfoot: 69.469969, F_lhip: 1.554463, F_rhip: 0.173882}
  close_legs:
    value: 3.2
    unit: deg
    u: 3.2
    tick: 139
    time_s: 27.8
    sensors: {F_lfoot: 0.0, F_rfoot: 54.101073, F_lhip: 1.000108, F_rhip: 0.000144}
  plant_left:
    value: 136.638737
    unit: N
    u: -89.2
    tick: 167
    time_s: 33.4
    sensors: {F_lfoot: 136.638737, F_rfoot: 0.0, F_lhip: 1.160486, F_rhip: 0.000144}
