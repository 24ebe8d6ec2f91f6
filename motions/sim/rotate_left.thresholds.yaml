motion: rotate_left
robot: musashi_olegs
source_sha256: 38a748b1c20a5fb43e0342352f651d078d31a89de74f1364a57735ea4f49bf44
taught: {by: script motions/teach/sim/rotate_left.yaml, backend: sim, at: '2026-12-22T12:12:18+00:00'}
thresholds:
  lift_left:
    value: 0.0
    unit: N
    u: -92.4
    tick: 15
    time_s: 3.0
    sensors: {F_lfoot: 0.0, F_rfoot: 54.033962, F_lhip: 0.854973, F_rhip: 0.592748}
  open_legs:
    value: 30.4
    unit: deg
    u: 30.4
    tick: 66
    time_s: 13.2
    sensors: {F_lfoot: 14.976982, F_rfoot: 18.721859, F_lhip: 0.675042, F_rhip: 0.528234}
  plant_left:
    value: 17.820755
    unit: N
    u: -92.4
    tick: 78
    time_s: 15.6
    sensors: {F_lfoot: 17.820755, F_rfoot: 20.732235, F_lhip: 0.661807, F_rhip: 0.522671}
  lift_right:
    value: 0.0
    unit: N
    u: -100.4
    tick: 108
    time_s: 21.6
    sensors: {F_lfoot: 19.680965, F_rfoot: 0.0, F_lhip: 0.404374, F_rhip: 0.906508}
  close_legs:
    value: 3.2
    unit: deg
    u: 3.2
    tick: 155
    time_s: 31.0
    sensors: {F_lfoot: 54.111212, F_rfoot: 0.0, F_lhip: 0.167068, F_rhip: 1.275272}
  plant_right:
    value: 9.601976
    unit: N
    u: -98.8
    tick: 170
    time_s: 34.0
    sensors: {F_lfoot: 50.746043, F_rfoot: 9.601976, F_lhip: 0.198007, F_rhip: 1.145798}
