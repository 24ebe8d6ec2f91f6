# motions/rotate_right.sw — Rotate-Right: the mirror of rotate_left (l and r swapped
# in the controls and the foot sensors; the condition on lH-r is kept).
# narrow: a smaller turn, the legs open this much less (navigation sweeps it)
motion rotate_right(narrow = 0 deg)
    robot musashi_olegs
    rate 5 Hz
    balance buttock p 5.0 i 0.03  # rotations use a smaller integral gain
    init T-p = 0 deg, K-p = 90 deg, H-p = -90 deg, H-r = 0 deg

    state lift_right:  rH-p := u step -2 deg until F_rfoot <= C
    state open_legs:   H-r := u step +2 deg until lH-r >= C - narrow
    state plant_right: rH-p := u step +2 deg until F_rfoot >= C
    state lift_left:   lH-p := u step -2 deg until F_lfoot <= C
    state close_legs:  H-r := u step -2 deg until lH-r <= C
    state plant_left:  lH-p := u step +2 deg until F_lfoot >= C
end
