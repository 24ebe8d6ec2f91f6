# The built-in robot description: MusashiOLegs as the paper uses it, seated on a
# caster chair. This file is the one source of truth for joints, limits, groups,
# sensors, units and muscles: the checker, the runtime, the mock, the simulator
# and the teaching panel all read it.
#
# Frame and signs (docs/conventions.md): x forward, y left, z up.
#   T-p < 0 leans the torso back;  K-p is knee flexion (90 deg seated, smaller is
#   more extended);  H-p < 0 raises the thigh (seated: -90 deg);  lH-r > 0 opens the
#   left leg outward and rH-r = -u opens the right one symmetrically;  T-r > 0
#   raises the left side of the torso.
#
# Joint limits and speeds are this project's choice (the paper gives none); the
# taught thresholds of the paper lie well inside them. The muscle moment arms are
# ILLUSTRATIVE values with the right signs and magnitudes for a human-sized leg,
# not measurements of the real robot: replace them with your robot's before
# driving real muscle modules.
name: musashi_olegs
description: MusashiOLegs, 13 joints (torso and legs), seated on a caster chair
angle_unit: deg

# name: {lower, upper, max_speed (angle_unit per second), default (seated posture)}
joints:
  T-r:  {lower: -30, upper: 30,  max_speed: 30, default: 0}
  T-p:  {lower: -40, upper: 40,  max_speed: 30, default: 0}
  T-y:  {lower: -45, upper: 45,  max_speed: 30, default: 0}
  lH-r: {lower: -30, upper: 45,  max_speed: 40, default: 0}
  lH-p: {lower: -130, upper: 30, max_speed: 40, default: -90}
  lH-y: {lower: -45, upper: 45,  max_speed: 40, default: 0}
  lK-p: {lower: 0, upper: 140,   max_speed: 40, default: 90}
  lK-y: {lower: -30, upper: 30,  max_speed: 40, default: 0}
  rH-r: {lower: -45, upper: 30,  max_speed: 40, default: 0}
  rH-p: {lower: -130, upper: 30, max_speed: 40, default: -90}
  rH-y: {lower: -45, upper: 45,  max_speed: 40, default: 0}
  rK-p: {lower: 0, upper: 140,   max_speed: 40, default: 90}
  rK-y: {lower: -30, upper: 30,  max_speed: 40, default: 0}

# A group sets its members to the same u; a leading '-' mirrors a member (-u).
# A group's value is its first member's (times that member's sign).
groups:
  K-p: [lK-p, rK-p]
  H-p: [lH-p, rH-p]
  H-r: [lH-r, -rH-r]

# Measured sensors. Loadcells: 4 per foot, summed, in newtons. FSRs: 4 FSR406 per
# buttock read as 10-bit values A, corrected to exp(A/100) and divided by
# exp(1023/100), so one FSR reads in (0, 1] raw and a side's sum in (0, 4].
sensors:
  F_lfoot: {unit: N, source: loadcell, side: left, channels: 4, range: [0, 500]}
  F_rfoot: {unit: N, source: loadcell, side: right, channels: 4, range: [0, 500]}
  F_lhip:  {unit: raw, source: fsr, side: left, channels: 4, range: [0, 4]}
  F_rhip:  {unit: raw, source: fsr, side: right, channels: 4, range: [0, 4]}

# Derived sensors: sums of measured ones, computed from the same snapshot.
derived:
  F_foot: {unit: N, sum: [F_lfoot, F_rfoot]}

fsr:
  adc_max: 1023      # 10-bit ADC
  divisor: 100.0     # corrected value exp(A / divisor), normalised by exp(adc_max / divisor)

# The buttock-contact balancer: PI on `joint` from left - right.
buttock:
  joint: T-r
  left: F_lhip
  right: F_rhip

# The chair as navigation plans with it (sw plan, sw go): a disc about the chair's pose
# that holds the five-star base (0.65 m across) and the feet reaching forward of it.
chair:
  radius_m: 0.40

safety:
  state_timeout_s: 60       # a state without `within` ends in a fault after this long
  stale_after_s: 0.5        # sensor data older than this is a fault
  safe_joint_speed: 10      # angle_unit per second, for going to p_init

# Muscles: moment arms in metres per radian of each joint they cross (length
# change dl = -arm * dtheta, so a positive arm shortens when the joint angle
# grows). ILLUSTRATIVE values, see the header.
muscles:
  - {name: l_rectus_abdominis,  arms: {T-p: 0.040, T-r: -0.015}, rest_length_m: 0.35, max_tension_n: 600, max_temperature_c: 70}
  - {name: r_rectus_abdominis,  arms: {T-p: 0.040, T-r: 0.015},  rest_length_m: 0.35, max_tension_n: 600, max_temperature_c: 70}
  - {name: l_erector_spinae,    arms: {T-p: -0.045, T-r: -0.020}, rest_length_m: 0.38, max_tension_n: 800, max_temperature_c: 70}
  - {name: r_erector_spinae,    arms: {T-p: -0.045, T-r: 0.020},  rest_length_m: 0.38, max_tension_n: 800, max_temperature_c: 70}
  - {name: l_external_oblique,  arms: {T-y: 0.030, T-r: -0.025}, rest_length_m: 0.30, max_tension_n: 500, max_temperature_c: 70}
  - {name: r_external_oblique,  arms: {T-y: -0.030, T-r: 0.025}, rest_length_m: 0.30, max_tension_n: 500, max_temperature_c: 70}
  - {name: l_iliopsoas,         arms: {lH-p: -0.035},             rest_length_m: 0.25, max_tension_n: 900, max_temperature_c: 70}
  - {name: l_gluteus_maximus,   arms: {lH-p: 0.050, lH-r: 0.010}, rest_length_m: 0.20, max_tension_n: 1200, max_temperature_c: 70}
  - {name: l_gluteus_medius,    arms: {lH-r: 0.040, lH-y: 0.010}, rest_length_m: 0.15, max_tension_n: 800, max_temperature_c: 70}
  - {name: l_adductor,          arms: {lH-r: -0.040},             rest_length_m: 0.22, max_tension_n: 800, max_temperature_c: 70}
  - {name: l_piriformis,        arms: {lH-y: -0.025},             rest_length_m: 0.12, max_tension_n: 400, max_temperature_c: 70}
  - {name: l_rectus_femoris,    arms: {lH-p: -0.030, lK-p: -0.040}, rest_length_m: 0.40, max_tension_n: 900, max_temperature_c: 70}
  - {name: l_hamstrings,        arms: {lH-p: 0.040, lK-p: 0.030}, rest_length_m: 0.42, max_tension_n: 1000, max_temperature_c: 70}
  - {name: l_vastus,            arms: {lK-p: -0.045},             rest_length_m: 0.30, max_tension_n: 1200, max_temperature_c: 70}
  - {name: l_popliteus,         arms: {lK-y: 0.015},              rest_length_m: 0.08, max_tension_n: 300, max_temperature_c: 70}
  - {name: l_biceps_femoris_sh, arms: {lK-y: -0.015, lK-p: 0.020}, rest_length_m: 0.25, max_tension_n: 500, max_temperature_c: 70}
  - {name: r_iliopsoas,         arms: {rH-p: -0.035},             rest_length_m: 0.25, max_tension_n: 900, max_temperature_c: 70}
  - {name: r_gluteus_maximus,   arms: {rH-p: 0.050, rH-r: 0.010}, rest_length_m: 0.20, max_tension_n: 1200, max_temperature_c: 70}
  - {name: r_gluteus_medius,    arms: {rH-r: 0.040, rH-y: 0.010}, rest_length_m: 0.15, max_tension_n: 800, max_temperature_c: 70}
  - {name: r_adductor,          arms: {rH-r: -0.040},             rest_length_m: 0.22, max_tension_n: 800, max_temperature_c: 70}
  - {name: r_piriformis,        arms: {rH-y: -0.025},             rest_length_m: 0.12, max_tension_n: 400, max_temperature_c: 70}
  - {name: r_rectus_femoris,    arms: {rH-p: -0.030, rK-p: -0.040}, rest_length_m: 0.40, max_tension_n: 900, max_temperature_c: 70}
  - {name: r_hamstrings,        arms: {rH-p: 0.040, rK-p: 0.030}, rest_length_m: 0.42, max_tension_n: 1000, max_temperature_c: 70}
  - {name: r_vastus,            arms: {rK-p: -0.045},             rest_length_m: 0.30, max_tension_n: 1200, max_temperature_c: 70}
  - {name: r_popliteus,         arms: {rK-y: 0.015},              rest_length_m: 0.08, max_tension_n: 300, max_temperature_c: 70}
  - {name: r_biceps_femoris_sh, arms: {rK-y: -0.015, rK-p: 0.020}, rest_length_m: 0.25, max_tension_n: 500, max_temperature_c: 70}

# The kinematic model (seatedwalk_dsl/kinematics.py) and the physics simulator's scene
# (runtime/backends/scene.py) are built from this section: link masses (kg) and lengths
# (m), and each joint's angle at which its link is straight (thigh horizontal forward,
# shank vertical); joints not named are straight at 0. ILLUSTRATIVE values of a
# human-sized lower body, like the muscles above.
body:
  masses: {pelvis: 4.0, torso: 20.0, thigh: 2.5, shank: 1.5, foot: 0.5}
  lengths: {thigh: 0.36, shank: 0.50, torso_com: 0.38, hip_spacing: 0.18}
  zero: {lH-p: -90, rH-p: -90, lK-p: 90, rK-p: 90}
  # Named points for task space (`lfoot.x := u step +1 cm`, `until lfoot.z >= ...`), in
  # the seat's frame: a spot `at` (m) on a link (pelvis, torso, l_thigh, l_shank, l_foot,
  # ...; `com`: the centre of mass); `chain`: the joints IK moves; `axes`: the coordinates
  # the chain controls (a target moves one of them and holds the others).
  points:
    lfoot: {link: l_foot, at: [0.04, 0, -0.055], chain: [lH-p, lK-p], axes: [x, z]}  # the sole
    rfoot: {link: r_foot, at: [0.04, 0, -0.055], chain: [rH-p, rK-p], axes: [x, z]}
    torso: {link: torso, at: [0, 0, 0.58], chain: [T-p], axes: [x]}  # the torso's top
    com:   {link: com, chain: [T-p], axes: [x]}
