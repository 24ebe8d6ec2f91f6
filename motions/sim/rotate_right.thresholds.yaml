motion: rotate_right
robot: musashi_olegs
source_sha256: 00cd6e5f1e40ab236fbb54af74842d6246e51639d2f997f7a633f5b0e7906efe
taught: {by: script motions/teach/sim/rotate_right.yaml, backend: sim, at: '2026-12-22T12:12:19+00:00'}
thresholds:
  lift_right:
    value: 0.0
    unit: N
    u: -92.4
    tick: 15
    time_s: 3.0
    sensors: {F_lfoot: 54.033962, F_rfoot: 0.0, F_lhip: 0.592748, F_rhip: 0.854973}
  open_legs:
    value: 30.4
    unit: deg
    u: 30.4
    tick: 66
    time_s: 13.2
    sensors: {F_lfoot: 18.721859, F_rfoot: 14.976982, F_lhip: 0.528234, F_rhip: 0.675042}
  plant_right:
    value: 17.820755
    unit: N
    u: -92.4
    tick: 78
    time_s: 15.6
    sensors: {F_lfoot: 20.732236, F_rfoot: 17.820755, F_lhip: 0.522671, F_rhip: 0.661807}
  lift_left:
    value: 0.0
    unit: N
    u: -100.4
    tick: 108
    time_s: 21.6
    sensors: {F_lfoot: 0.0, F_rfoot: 19.680965, F_lhip: 0.906508, F_rhip: 0.404374}
  close_legs:
    value: 3.2
    unit: deg
    u: 3.2
    tick: 155
    time_s: 31.0
    sensors: {F_lfoot: 0.0, F_rfoot: 54.111275, F_lhip: 1.275272, F_rhip: 0.167068}
  plant_left:
    value: 9.602729
    unit: N
    u: -98.8
    tick: 170
    time_s: 34.0
    sensors: {F_lfoot: 9.602729, F_rfoot: 50.745766, F_lhip: 1.145798, F_rhip: 0.198007}
