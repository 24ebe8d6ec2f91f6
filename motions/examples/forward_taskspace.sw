# motions/examples/forward_taskspace.sw — move_forward (motions/move_forward.sw) with its
# reach and its pull in task space: the feet's x, in metres, instead of the knee angle.
# IK moves each leg's hip and knee (lH-p, lK-p) so that the sole goes straight forward and
# back at the height it had when the state began; the paper's knee alone swings it on an
# arc that rises 10 cm as the knee extends.
motion forward_taskspace
    robot musashi_olegs
    rate 5 Hz
    balance buttock p 5.0 i 0.3
    init T-p = 0 deg, K-p = 90 deg, H-p = -90 deg, H-r = 0 deg

    # Feet off, and 1 s more of leaning back: leaning rocks the whole robot back on the
    # seat, so the floor, seen from the seat, rises ahead of the feet; a sole reaching
    # forward at its own height clears it only with about 10 deg more lean than it takes
    # to unload the feet (in the simulator without the dwell the soles touch down as they
    # reach and push the chair back in some loops). It cannot end on the feet's height
    # instead: `lfoot.z` is where the commanded joints put the sole relative to the seat,
    # and leaning back turns no leg joint.
    state lean_back: T-p := u step -2 deg until F_foot <= C for 1 s
    state reach:     lfoot.x := u step +2 cm, rfoot.x := u step +2 cm until lfoot.x >= C
    state lean_fwd:  T-p := u step +2 deg until F_foot >= C
    # Pull the soles back along the floor at their height: the chair comes forward.
    state pull:      lfoot.x := u step -1 cm, rfoot.x := u step -1 cm until lfoot.x <= C within 60 s
end
