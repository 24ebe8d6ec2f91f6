motion: rotate_left
robot: musashi_olegs
source_sha256: 38a748b1c20a5fb43e0342352f651d078d31a89de74f1364a57735ea4f49bf44
taught: {by: script motions/teach/sim/rotate_left.yaml, backend: sim, at: '2026-12-13T06:00:01+00:00'}
thresholds:
  lift_left:
    value: 0.0
    unit: N
    u: -91.6
    tick: 14
    time_s: 2.8
    sensors: {F_lfoot: 0.0, F_rfoot: 47.255015, F_lhip: 1.03456, F_rhip: 0.846777}
  open_legs:
    value: 30.4
    unit: deg
    u: 30.4
    tick: 65
    time_s: 13.0
    sensors: {F_lfoot: 14.949202, F_rfoot: 53.212335, F_lhip: 1.14712, F_rhip: 0.591477}
  plant_left:
    value: 13.860682
    unit: N
    u: -91.6
    tick: 77
    time_s: 15.4
    sensors: {F_lfoot: 13.860682, F_rfoot: 52.190614, F_lhip: 1.152367, F_rhip: 0.606109}
  lift_right:
    value: 0.0
    unit: N
    u: -95.6
    tick: 98
    time_s: 19.6
    sensors: {F_lfoot: 81.093546, F_rfoot: 0.0, F_lhip: 0.185465, F_rhip: 1.469741}
  close_legs:
    value: 3.2
    unit: deg
    u: 3.2
    tick: 145
    time_s: 29.0
    sensors: {F_lfoot: 54.512397, F_rfoot: 0.0, F_lhip: 1.506689, F_rhip: 0.000144}
  plant_right:
    value: 31.92814
    unit: N
    u: -91.6
    tick: 168
    time_s: 33.6
    sensors: {F_lfoot: 23.013344, F_rfoot: 31.92814, F_lhip: 0.916884, F_rhip: 0.907762}
