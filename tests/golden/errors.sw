# Mistakes a user makes, one of each kind, for the golden diagnostics.
motion move_forward
    robot musashi_olegs
    rate 5 Hz
    balance buttock p 5.0 i 0.3
    init T-p = 0 deg, K-p = 200 deg, H-p = -90 deg, H-r = 0 deg

    state lean_back:  T-p := u step -2 deg until F_foot <= C
    state extend:     lK-q := u step -3 deg until lK-p <= C
    state lean_fwd:   T-p := u step +2 N until F_fot >= C
    state bend_knees: K-p := u step +2 deg until lK-p <= 40 deg within 60 s
    state roll:       T-r := u step 1 deg until F_lhip >= 1.5 raw
end

sequence carry
    move_forward x0
    rotate_rigth x1
end
