# motions/rotate_left.sw — Rotate-Left of seated walk (paper, section IV-C)
# narrow: a smaller turn, the legs open this much less (navigation sweeps it)
motion rotate_left(narrow = 0 deg)
    robot musashi_olegs
    rate 5 Hz
    balance buttock p 5.0 i 0.03  # rotations use a smaller integral gain
    init T-p = 0 deg, K-p = 90 deg, H-p = -90 deg, H-r = 0 deg

    # Lift the left foot and open the legs; plant it; lift the right foot and
    # close the legs: the chair swivels about the planted foot.
    state lift_left:   lH-p := u step -2 deg until F_lfoot <= C
    state open_legs:   H-r := u step +2 deg until lH-r >= C - narrow
    state plant_left:  lH-p := u step +2 deg until F_lfoot >= C
    state lift_right:  rH-p := u step -2 deg until F_rfoot <= C
    state close_legs:  H-r := u step -2 deg until lH-r <= C
    state plant_right: rH-p := u step +2 deg until F_rfoot >= C
end
