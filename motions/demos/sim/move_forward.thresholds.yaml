motion: move_forward
robot: musashi_olegs
source_sha256: cedf469a142953efb34fbefb31b9fcfc12b42f2a6cf61239d7dd6b534842b91d
taught: {by: sw extract runs/demo-sim-move_forward.jsonl, backend: sim, at: '2026-12-22T13:04:43+00:00'}
thresholds:
  T-p_down:
    value: 0.0
    unit: N
    extracted:
      ticks:
        runs/demo-sim-move_forward.jsonl: [11, 151, 282]
      mean: 0.0
      spread: 0.0
      repetitions: 3
  K-p_down:
    value: 54.933
    unit: deg
    extracted:
      ticks:
        runs/demo-sim-move_forward.jsonl: [46, 186, 331]
      mean: 54.933
      spread: 0.4
      repetitions: 3
  T-p_up:
    value: 80.234
    unit: N
    extracted:
      ticks:
        runs/demo-sim-move_forward.jsonl: [83, 213, 384]
      mean: 81.354
      spread: 0.7136
      repetitions: 3
  K-p_up:
    value: 89.8
    unit: deg
    extracted:
      ticks:
        runs/demo-sim-move_forward.jsonl: [118, 241, 433]
      mean: 90.0
      spread: 5.684e-14
      repetitions: 3
