# bench/paddle.sw: move_forward (its thresholds as the paper taught them, written fixed) with
# what the engine's general path runs: a dwell, a branch, two targets in one state, an and,
# a guard `on` exit
motion paddle
    robot musashi_olegs
    rate 5 Hz
    balance buttock p 5.0 i 0.3
    init T-p = 0 deg, K-p = 90 deg, H-p = -90 deg, H-r = 0 deg
    on F_lhip <= 0.05 raw and F_rhip <= 0.05 raw for 0.4 s -> fail  # the robot left the seat

    state lean_back:  T-p := u step -2 deg until F_foot <= 0 N for 0.4 s
    state extend:     K-p := u step -3 deg, T-p := u step -0.5 deg  # the torso keeps the feet light
        until lK-p <= 51.3 deg
        until F_foot >= 60 N -> lean_back  # the feet took weight again: unload them first
    state lean_fwd:   T-p := u step +2 deg until F_foot >= 75.8 N and T-p >= 0 deg
    state bend_knees: K-p := u step +1 deg until lK-p >= 90 deg within 60 s
end
