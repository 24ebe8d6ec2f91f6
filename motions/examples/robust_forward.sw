# motions/examples/robust_forward.sw — move_forward (motions/move_forward.sw) made robust
# to sensor noise and to a landing foot's impact: dwell on its force exits, a guard on the
# buttock imbalance. Each value below is chosen from a measurement, given beside it.
motion robust_forward
    robot musashi_olegs
    rate 5 Hz
    balance buttock p 5.0 i 0.3
    init T-p = 0 deg, K-p = 90 deg, H-p = -90 deg, H-r = 0 deg

    # Guard: the buttock imbalance. With the balancer it stays within 0.24 raw (mock, 10
    # loops, seeds 1-5); without it the body creeps 0.70 raw a loop and the mock falls at
    # 1.7 raw in loop 3. 1.0 raw is four times what the balancer lets through and one loop
    # of creep short of the fall: a safe stop there instead of a fall. The dwell: the
    # creep adds 0.02 raw a tick at most, so 0.4 s (2 readings) costs 0.04 raw of that
    # margin and ignores a one-reading transient of the FSRs.
    sensor imbalance = F_lhip - F_rhip
    on abs(imbalance) >= 1.0 raw for 0.4 s -> fail

    # Feet off: the loadcells' noise on F_foot is 0.7 N rms (mock, --seed); with the feet
    # in the air, clamped at 0 N, they read 0.4 +- 0.4 N, so `F_foot <= 0 N` holds on one
    # reading in four: move_forward, seeded, leans back to anywhere from -14 to -38 deg
    # waiting for that luck. C is taught under 2 N, about three times the noise, which
    # feet in the air read 997 times in 1000 (this motion stops at -16 deg every time);
    # 2 readings in a row (0.4 s) keep one low reading of feet still on the floor (4 N,
    # one step before) from counting.
    state lean_back:  T-p := u step -2 deg until F_foot <= C for 0.4 s
    state extend:     K-p := u step -3 deg until lK-p <= C
    # Feet loaded: on compliant legs a landing foot overshoots its load (in the simulator
    # with servos of 800 and 600 N m/rad at the hips and knees it read 115-119 N for one
    # 5 Hz reading, then 44-46 N, against a taught C of 81 N: move_forward took it for the
    # load in half its loops). Two readings in a row reject a one-reading transient; each
    # reading more costs one more 2 deg of lean (about 6 N on the feet).
    state lean_fwd:   T-p := u step +2 deg until F_foot >= C for 0.4 s
    state bend_knees: K-p := u step +1 deg until lK-p >= C within 60 s
end
