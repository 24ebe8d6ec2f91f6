motion: move_forward
robot: musashi_olegs
source_sha256: 2267312968324b359b5447a9da8559f691f4688eaba5b2682f2061d9d3ac69ec
taught: {by: script motions/teach/sim/move_forward.yaml, backend: sim, at: '2026-12-13T05:17:52+00:00'}
thresholds:
  lean_back:
    value: 0.0
    unit: N
    u: -32.4
    tick: 94
    time_s: 18.8
    sensors: {F_lfoot: 0.0, F_rfoot: 0.0, F_lhip: 1.097695, F_rhip: 1.097695}
  extend:
    value: 54.8
    unit: deg
    u: 54.8
    tick: 151
    time_s: 30.2
    sensors: {F_lfoot: 0.0, F_rfoot: 0.0, F_lhip: 1.097695, F_rhip: 1.097695}
  lean_fwd:
    value: 61.099453
    unit: N
    u: -2.0
    tick: 247
    time_s: 49.4
    sensors: {F_lfoot: 30.549671, F_rfoot: 30.549782, F_lhip: 0.889788, F_rhip: 0.889788}
  bend_knees:
    value: 90.2
    unit: deg
    u: 90.2
    tick: 318
    time_s: 63.6
    sensors: {F_lfoot: 30.656412, F_rfoot: 30.656413, F_lhip: 0.893637, F_rhip: 0.893637}
