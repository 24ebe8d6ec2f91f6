# motions/move_backward.sw — Move-Backward of seated walk (paper, section IV-C)
# shorten: a shorter push, the knees extend this much less (navigation sweeps it)
motion move_backward(shorten = 0 deg)
    robot musashi_olegs
    rate 5 Hz
    balance buttock p 5.0 i 0.3
    init T-p = 0 deg, K-p = 90 deg, H-p = -90 deg, H-r = 0 deg

    # Unload the feet, bring them under the chair, load them, then push the
    # chair back by extending the knees.
    state lean_back:    T-p := u step -2 deg until F_foot <= C
    state bend_knees:   K-p := u step +3 deg until K-p >= C
    state lean_fwd:     T-p := u step +2 deg until F_foot >= C
    state extend_knees: K-p := u step -1 deg until K-p <= C + shorten
end
