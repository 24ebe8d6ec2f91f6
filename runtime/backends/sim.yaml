# Parameters of the physics scene (runtime/backends/scene.py) that are not the robot's: the
# chair, the contacts, the actuators' servo gains, the sensors' scale. The robot's joints,
# limits, masses and lengths come from its description.
timestep_s: 0.002
# Sliding friction; the foot pads and casters take precedence over the floor (priority), so
# their values are the ones that act. Soles 0.5: a robot's hard soles on a lab floor.
# Casters 0.07: a caster chair resists being set moving by a few percent of the weight on
# it (each loop its casters must swivel into line and start to roll), here a sliding friction.
friction: {floor: 1.0, foot: 0.5, caster: 0.07, buttock: 0.8}
chair: {base_mass: 6.0, seat_mass: 3.0, seat_height: 0.35, casters: 5, caster_radius_m: 0.3}
# Position servos: stiffness (N m/rad) and joint damping (N m s/rad). A leg held out in the
# air sags under its own weight by torque / kp: the hips and knees are stiff enough that a
# commanded foot point and the physical foot agree within 1 cm (tests/test_taskspace_run.py).
gains:
  torso: {kp: 1500, kd: 60}
  hip: {kp: 2400, kd: 69}
  knee: {kp: 1200, kd: 35}
# What the robot sits on, and with. `thigh_rest_m`: where each thigh rests on the seat (m
# from the hip): a seated body rests on its thighs as well as its buttocks, and the seat's
# front edge falls away from them (a waterfall edge); []: the buttocks alone carry it.
# `skin_s`: the soft skin over the buttock sensors and under the thighs, `sole_s`: the
# soles' rubber, as MuJoCo contact time constants (s; 0: MuJoCo's default, nearly rigid).
seat: {skin_s: 0.15, sole_s: 0.1, thigh_rest_m: [0.06, 0.12]}
# A viscoelastic foam cushion: under each buttock two strips running front to back (a
# thigh rests on whichever is under it). Per buttock: its stiffness (N/m; 14000: the robot sinks
# 12 mm into it; 0: no cushion, a rigid seat), its creep time constant (s: seat foam gives
# under a load over seconds), its thickness (m).
cushion: {stiffness_n_per_m: 14000.0, creep_s: 8.0, depth_m: 0.06}
fsr_full_scale_n: 150.0  # the force at which one FSR406 reads 1023 counts (no saturation when leaning)
# The links' masses (the robot description's) times these factors; 1.0: as described.
mass_scale: {pelvis: 1.0, torso: 1.0, thigh: 1.0, shank: 1.0, foot: 1.0}
payload: {mass_kg: 0.0, pos_m: [0.0, 0.2, 0.25]}   # a bag on the torso (torso frame); 0 kg: none
# Scenes drawn around this one (`sw experiments --robot sim --randomize N`): each scene
# multiplies every value below by a factor drawn uniformly from its range, independently.
randomize:
  friction.foot: [0.8, 1.2]        # the soles on a clean or a dusty floor
  friction.caster: [0.7, 1.3]      # casters: wheel tread, bearings, the floor's finish
  chair.seat_height: [0.943, 1.057]  # +-2 cm: where the gas lift was left
  cushion.stiffness_n_per_m: [0.7, 1.3]  # foam of one grade, new or worn
  cushion.creep_s: [0.5, 2.0]      # how slowly it gives: warm or cold, its age
  seat.skin_s: [0.8, 1.2]          # the silicone skin over the buttocks and thighs
  mass_scale.torso: [0.9, 1.1]     # the upper body: cables, boards, batteries fitted or not
  mass_scale.thigh: [0.9, 1.1]     # the legs' muscles and their drivers
  mass_scale.shank: [0.9, 1.1]
  mass_scale.foot: [0.9, 1.1]
