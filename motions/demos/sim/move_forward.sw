# Extracted by sw extract from 1 recording(s), 3 repetition(s): demo-sim-move_forward.jsonl
# Thresholds (C) in move_forward.thresholds.yaml; the report says why each exit.
motion move_forward
    robot musashi_olegs
    rate 5 Hz
    balance buttock p 5 i 0.3  # the gains the logs' headers give (p 5, i 0.3)
    init T-p = 0 deg, K-p = 90 deg

    state T-p_down: T-p := u step -1.6 deg until F_foot <= C
    state K-p_down: K-p := u step -1.6 deg until lK-p <= C
    state T-p_up:   T-p := u step +1.6 deg until F_foot >= C
    state K-p_up:   K-p := u step +1.6 deg until lK-p >= C
end
