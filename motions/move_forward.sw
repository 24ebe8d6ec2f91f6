# motions/move_forward.sw — Move-Forward of seated walk (paper, section IV-C)
# shorten: a shorter stride, the knees extend this much less (navigation sweeps it)
motion move_forward(shorten = 0 deg)
    robot musashi_olegs          # built-in robot description, or a path: robot "robots/x.yaml"
    rate 5 Hz                    # control period (default 5 Hz)
    balance buttock p 5.0 i 0.3  # PI balancer on T-r; omit the line for none
    init T-p = 0 deg, K-p = 90 deg, H-p = -90 deg, H-r = 0 deg

    # Unload the feet by leaning back, extend the knees while they are light,
    # load them by leaning forward, then pull the chair by bending the knees.
    state lean_back:  T-p := u step -2 deg until F_foot <= C
    state extend:     K-p := u step -3 deg until lK-p <= C + shorten
    state lean_fwd:   T-p := u step +2 deg until F_foot >= C
    state bend_knees: K-p := u step +1 deg until lK-p >= C within 60 s
end
