motion: move_forward
robot: musashi_olegs
thresholds:
  lean_back:  {value: 0.0, unit: deg}
  extend:     {value: 51.3, unit: deg}
  lean_fwd:   {value: 75.8, unit: N}
  gone:       {value: 1.0, unit: N}
