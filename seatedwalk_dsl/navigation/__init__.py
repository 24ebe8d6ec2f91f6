"""Navigation: reach a pose on a map by composing taught motions (`sw sweep`, `sw model`,
`sw plan`, `sw go`).

- `geometry`: poses in the plane, and one loop's displacement in the chair's frame;
- `model`: the model file: per motion and parameter value, one loop's displacement (mean
  and covariance) and duration, and the parameter's fitted effect;
- `learn`: a model from run logs that know the chair's pose;
- `grid`: an occupancy grid in the ROS map_server format, the chair a disc on it;
- `planner`: the search for the fastest sequence of loops that reaches a goal, on
  `wavefront`, the map as the search reads it;
- `picture`: the plan (and the path driven) drawn over the map;
- `write`: a plan as a `.sw` sequence.

Nothing here imports the runtime: `sw go` (commands/go.py) runs the loops.
"""
