# motions/carry_bag.sw — the paper's bag-carrying run
use "move_forward.sw"
use "rotate_right.sw"

sequence carry_bag
    move_forward x4
    rotate_right x1
    move_forward x2
end
