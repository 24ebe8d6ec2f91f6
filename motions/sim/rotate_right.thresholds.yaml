motion: rotate_right
robot: musashi_olegs
source_sha256: 00cd6e5f1e40ab236fbb54af74842d6246e51639d2f997f7a633f5b0e7906efe
taught: {by: script motions/teach/sim/rotate_right.yaml, backend: sim, at: '2026-12-13T04:49:02+00:00'}
thresholds:
  lift_right:
    value: 0.0
    unit: N
    u: -91.6
    tick: 14
    time_s: 2.8
    sensors: {F_lfoot: 47.265145, F_rfoot: 0.0, F_lhip: 0.846777, F_rhip: 1.034997}
  open_legs:
    value: 30.4
    unit: deg
    u: 30.4
    tick: 65
    time_s: 13.0
    sensors: {F_lfoot: 53.922467, F_rfoot: 14.403573, F_lhip: 0.588198, F_rhip: 1.14712}
  plant_right:
    value: 13.518904
    unit: N
    u: -91.6
    tick: 77
    time_s: 15.4
    sensors: {F_lfoot: 52.680262, F_rfoot: 13.518904, F_lhip: 0.602763, F_rhip: 1.152367}
  lift_left:
    value: 2.134742
    unit: N
    u: -94.8
    tick: 96
    time_s: 19.2
    sensors: {F_lfoot: 2.134742, F_rfoot: 78.780685, F_lhip: 1.429166, F_rhip: 0.225149}
  close_legs:
    value: 3.2
    unit: deg
    u: 3.2
    tick: 143
    time_s: 28.6
    sensors: {F_lfoot: 0.0, F_rfoot: 43.054719, F_lhip: 0.949553, F_rhip: 0.935405}
  plant_left:
    value: 39.244404
    unit: N
    u: -92.4
    tick: 159
    time_s: 31.8
    sensors: {F_lfoot: 39.244404, F_rfoot: 26.120998, F_lhip: 1.009778, F_rhip: 0.718392}
