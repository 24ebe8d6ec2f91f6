# Mistakes a user makes with the second edition, one of each kind, for the golden diagnostics.
motion paddle(knee = 60 deg, load = 5 N, load = 6 N)
    rate 10 Hz
    sensor imbalance = F_lhip - F_lfoot
    on abs(F_lhip - F_rhip) >= 3.0 raw for 0.4 s -> fial

    state lift:    lH-p := u step -2 deg until F_lfoot <= 0 N for 0.4 s within 30 s
    state extend:  lK-p := u step -3 deg until lK-p <= kne
    state plant:   lH-p := u step +2 deg
        until F_lfoot >= C_ for 0.2 s
        until lH-p >= -60 deg -> lfit
    state pull:    lK-p := u step +2 deg, K-p := u step -1 deg
        until lK-p >= 88 deg and F_lfoot >= load -> loop
    state retract: go lK-p = 90 deg, lH-p = -90 deg in 1 s -> lift
end

sequence twice
    paddle(knee = 55 N) x2
end
