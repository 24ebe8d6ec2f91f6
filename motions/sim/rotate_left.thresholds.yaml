motion: rotate_left
robot: musashi_olegs
source_sha256: 38a748b1c20a5fb43e0342352f651d078d31a89de74f1364a57735ea4f49bf44
taught: {by: script motions/teach/sim/rotate_left.yaml, backend: sim, at: '2026-12-13T05:16:48+00:00'}
thresholds:
  lift_left:
    value: 0.0
    unit: N
    u: -91.6
    tick: 14
    time_s: 2.8
    sensors: {F_lfoot: 0.0, F_rfoot: 47.265145, F_lhip: 1.034997, F_rhip: 0.846777}
  open_legs:
    value: 30.4
    unit: deg
    u: 30.4
    tick: 65
    time_s: 13.0
    sensors: {F_lfoot: 14.403573, F_rfoot: 53.922467, F_lhip: 1.14712, F_rhip: 0.588198}
  plant_left:
    value: 13.518904
    unit: N
    u: -91.6
    tick: 77
    time_s: 15.4
    sensors: {F_lfoot: 13.518904, F_rfoot: 52.680262, F_lhip: 1.152367, F_rhip: 0.602763}
  lift_right:
    value: 0.0
    unit: N
    u: -95.6
    tick: 98
    time_s: 19.6
    sensors: {F_lfoot: 81.778078, F_rfoot: 0.0, F_lhip: 0.183068, F_rhip: 1.469741}
  close_legs:
    value: 3.2
    unit: deg
    u: 3.2
    tick: 145
    time_s: 29.0
    sensors: {F_lfoot: 57.595877, F_rfoot: 0.0, F_lhip: 1.295302, F_rhip: 0.000144}
  plant_right:
    value: 14.403908
    unit: N
    u: -91.6
    tick: 168
    time_s: 33.6
    sensors: {F_lfoot: 14.417508, F_rfoot: 14.403908, F_lhip: 1.000108, F_rhip: 0.000144}
