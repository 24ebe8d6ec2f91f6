motion: rotate_left
robot: musashi_olegs
source_sha256: 38a748b1c20a5fb43e0342352f651d078d31a89de74f1364a57735ea4f49bf44
taught: {by: script motions/teach/sim/rotate_left.yaml, backend: sim, at: '2026-12-15T16:12:48+00:00'}
thresholds:
  lift_left:
    value: 0.0
    unit: N
    u: -90.8
    tick: 13
    time_s: 2.6
    sensors: {F_lfoot: 0.0, F_rfoot: 72.999038, F_lhip: 0.369063, F_rhip: 1.328149}
  open_legs:
    value: 30.4
    unit: deg
    u: 30.4
    tick: 64
    time_s: 12.8
    sensors: {F_lfoot: 9.518996, F_rfoot: 54.958015, F_lhip: 1.22048, F_rhip: 0.545009}
  plant_left:
    value: 9.780105
    unit: N
    u: -90.8
    tick: 76
    time_s: 15.2
    sensors: {F_lfoot: 9.780105, F_rfoot: 54.396787, F_lhip: 1.213743, F_rhip: 0.556018}
  lift_right:
    value: 0.0
    unit: N
    u: -92.4
    tick: 92
    time_s: 18.4
    sensors: {F_lfoot: 69.469969, F_rfoot: 0.0, F_lhip: 0.173882, F_rhip: 1.554463}
  close_legs:
    value: 3.2
    unit: deg
    u: 3.2
    tick: 139
    time_s: 27.8
    sensors: {F_lfoot: 54.101073, F_rfoot: 0.0, F_lhip: 0.000144, F_rhip: 1.000108}
  plant_right:
    value: 136.638737
    unit: N
    u: -89.2
    tick: 167
    time_s: 33.4
    sensors: {F_lfoot: 0.0, F_rfoot: 136.638737, F_lhip: 0.000144, F_rhip: 1.160486}
