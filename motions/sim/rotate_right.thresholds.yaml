motion: rotate_right
robot: musashi_olegs
source_sha256: 00cd6e5f1e40ab236fbb54af74842d6246e51639d2f997f7a633f5b0e7906efe
taught: {by: script motions/teach/sim/rotate_right.yaml, backend: sim, at: '2026-12-13T06:00:02+00:00'}
thresholds:
  lift_right:
    value: 0.0
    unit: N
    u: -91.6
    tick: 14
    time_s: 2.8
    sensors: {F_lfoot: 47.255015, F_rfoot: 0.0, F_lhip: 0.846777, F_rhip: 1.03456}
  open_legs:
    value: 30.4
    unit: deg
    u: 30.4
    tick: 65
    time_s: 13.0
    sensors: {F_lfoot: 53.212335, F_rfoot: 14.949202, F_lhip: 0.591477, F_rhip: 1.14712}
  plant_right:
    value: 13.860682
    unit: N
    u: -91.6
    tick: 77
    time_s: 15.4
    sensors: {F_lfoot: 52.190614, F_rfoot: 13.860682, F_lhip: 0.606109, F_rhip: 1.152367}
  lift_left:
    value: 0.0
    unit: N
    u: -95.6
    tick: 98
    time_s: 19.6
    sensors: {F_lfoot: 0.0, F_rfoot: 81.093546, F_lhip: 1.469741, F_rhip: 0.185465}
  close_legs:
    value: 3.2
    unit: deg
    u: 3.2
    tick: 145
    time_s: 29.0
    sensors: {F_lfoot: 0.0, F_rfoot: 54.512397, F_lhip: 0.000144, F_rhip: 1.506689}
  plant_left:
    value: 31.92814
    unit: N
    u: -91.6
    tick: 168
    time_s: 33.6
    sensors: {F_lfoot: 31.92814, F_rfoot: 23.013344, F_lhip: 0.907762, F_rhip: 0.916884}
