"""The MuJoCo scene of the seated robot on a caster chair, generated from the robot description.

One source of truth: joints, their limits and names, link masses and lengths come from
the description (its `body` section), placed by the kinematic model
(`seatedwalk_dsl.kinematics`: the bodies, where each sits on its parent, the joint that
turns it, where its masses are), so that the scene and the model cannot drift apart; the
chair, contacts and servo gains come from `sim.yaml`. What is the scene's own is the
shapes of those masses (a box, a capsule, a pad's sphere) and the small inertia of a
joint's body. The torso is `T-r -> T-p -> T-y`; each leg `H-y -> H-r -> H-p -> K-p -> K-y`
(yaw before roll, or roll and yaw lock together when seated). A joint's scene angle is
its description angle minus its `body.zero` (thigh horizontal at H-p = -90 deg, shank
vertical at K-p = 90 deg). Touch sensors stand for the 4 loadcells under each foot and the
4 FSRs under each buttock; the buttock-seat contacts are explicit pairs (MuJoCo ignores
contacts between a body and its parent). Each named point on a link (`body.points`, the
centre of mass aside) is a site `point_<name>` there, for tools to read the physical point.

What the robot sits on (`sim.yaml`'s `seat` and `cushion`): the thighs rest on the seat
behind its front edge as well as the buttocks; the buttocks' and thighs' skin and the
soles are soft contacts; the seat carries a viscoelastic foam cushion, two strips a side
running front to back, that creeps under a load it carries for seconds. A fall is the
pelvis rolling on the seat to its stop (runtime/backends/sim.py).
"""

from __future__ import annotations

import math
from pathlib import Path

from ... import kinematics as kin
from ..params import load_params as _load

GRAVITY = -9.81
AXES = {0: "1 0 0", 1: "0 1 0", 2: "0 0 1"}  # a joint's axis, by kinematics.Link.axis
INERTIA = "1e-4 1e-4 1e-4"  # a joint's small body (its mass: kinematics.JOINT_MASS)
JOINT_BODIES = ("torso_roll", "torso_pitch", "hip_yaw", "hip_roll", "knee")  # a joint's, small
SEAT_HALF = (0.22, 0.22, 0.025)  # the seat's top: 44 cm square, 5 cm thick
PAD_R = 0.02  # a buttock or thigh contact's sphere
# a thigh's contact spheres hang below its axis so that they touch the seat's top when the
# thigh is level (H-p = -90 deg): the hip joint's height over the seat, less a radius
THIGH_PAD_Z = -(kin.PELVIS_Z + kin.HIP_Z - SEAT_HALF[2]) + PAD_R


def load_params(path: Path | None = None) -> dict:
    return _load("sim.yaml", path)


class SceneError(Exception):
    pass


def _num(x: float) -> str:
    return "0" if x == 0 else repr(float(x))  # exact (never "-0.0")


def _vec(v) -> str:
    return " ".join(_num(x) for x in v)


def _joint(robot, name: str, axis: int, angle) -> str:
    j = robot.joints[name]
    zero = robot.body.zero.get(name, 0.0)
    lo, hi = angle(j.lower - zero), angle(j.upper - zero)
    return (f'<joint name="{name}" axis="{AXES[axis]}" class="{_group(name)}" '
            f'range="{lo:.5f} {hi:.5f}"/>')


def _pads(side_names, pads, geom: str, site: str) -> str:
    """Contact pads (`pads`: (where, kg)), each a geom and a touch sensor's site (named and
    classed `<side>_<geom><i>`, `<side>_<site><i>`)."""
    out = ""
    for k, (at, kg) in enumerate(pads):
        side, i = side_names[k]
        out += (f'<geom name="{side}_{geom}{i}" class="{geom}" pos="{_vec(at)}" '
                f'mass="{_num(kg)}"/><site name="{side}_{site}{i}" class="{site}" '
                f'pos="{_vec(at)}"/>')
    return out


def _role(link: kin.Link) -> str:
    return link.name.split("_", 1)[1] if link.name[:2] in ("l_", "r_") else link.name


def _scale(link: kin.Link, params: dict) -> float:
    """`mass_scale` of a link's main mass (a scene drawn around the nominal one)."""
    return params["mass_scale"].get(_role(link), 1.0)


def _shapes(link: kin.Link, params: dict) -> str:
    """The geoms of a link's masses (where and how heavy: the kinematic model's)."""
    role = _role(link)
    if role in JOINT_BODIES:
        ((at, kg),) = link.masses
        return f'<inertial pos="{_vec(at)}" mass="{_num(kg)}" diaginertia="{INERTIA}"/>'
    (at, kg), *pads = link.masses
    kg *= _scale(link, params)
    if role == "pelvis":
        n = len(kin.BUTTOCK_PADS)
        names = [("lr"[k // n], k % n) for k in range(len(pads))]
        return (f'<geom class="vis" type="box" pos="{_vec(at)}" size="0.08 0.14 0.05" '
                f'mass="{_num(kg)}"/>' + _pads(names, pads, "butt", "fsr"))
    if role == "torso":
        return (f'<geom class="vis" type="capsule" fromto="0 0 0 0 0 {at[2] - 0.2:.3f}" '
                f'size="0.04"/><geom class="vis" type="box" pos="{_vec(at)}" '
                f'size="0.1 0.16 0.2" mass="{_num(kg)}"/>{_payload(params.get("payload"))}')
    if role in ("thigh", "shank"):  # a capsule from the joint, its mass at its middle
        rest = "".join(f'<geom name="{link.name[0]}_thigh{i}" class="butt" pos="{_num(x)} 0 '
                       f'{_num(THIGH_PAD_Z)}"/>' for i, x in enumerate(
                           params["seat"]["thigh_rest_m"] if role == "thigh" else ()))
        return (f'<geom class="vis" type="capsule" fromto="0 0 0 {_vec(2 * x for x in at)}" '
                f'size="{0.045 if role == "thigh" else 0.04}" mass="{_num(kg)}"/>{rest}')
    if role == "foot":
        names = [(link.name[0], k) for k in range(len(pads))]
        return (f'<geom class="vis" type="box" pos="{_vec(at)}" size="0.1 0.05 0.015" '
                f'mass="{_num(kg)}"/>' + _pads(names, pads, "pad", "lc"))
    raise SceneError(f"the scene has no shape for link `{link.name}`")


PELVIS_JOINTS = """
          <joint name="pelvis_z" type="slide" axis="0 0 1" range="-0.02 0.05" damping="20"/>
          <joint name="pelvis_pitch" type="hinge" axis="0 1 0" range="-0.2 0.2" damping="5"/>
          <joint name="pelvis_roll" type="hinge" axis="1 0 0" range="-0.2 0.2" damping="5"/>"""


def _checked_seat(p: dict, tree) -> dict:
    """sim.yaml's `seat` and `cushion`, refused (SceneError) where the physics would be
    nonsense rather than merely unusual."""
    seat, cushion = p["seat"], p.get("cushion") or {}
    for key, value in (("seat.skin_s", seat["skin_s"]), ("seat.sole_s", seat["sole_s"]),
                       *((f"cushion.{k}", cushion[k]) for k in ("stiffness_n_per_m",
                                                                 "creep_s", "depth_m")
                         if k in cushion)):
        if not _number(value) or value < 0:
            raise SceneError(f"sim.yaml `{key}`: {value!r} is not a number >= 0")
    if cushion.get("stiffness_n_per_m") and not 0 < cushion["depth_m"] <= 0.2:
        raise SceneError(f"sim.yaml `cushion.depth_m`: {cushion['depth_m']!r} m is not a foam's "
                         "thickness (more than 0, at most 0.2)")
    roles = {_role(link) for link in tree} - set(JOINT_BODIES)  # the links of a mass
    for role, factor in (p.get("mass_scale") or {}).items():
        if role not in roles:
            raise SceneError(f"sim.yaml `mass_scale.{role}`: the robot has no link `{role}` "
                             f"(its links: {', '.join(sorted(roles))})")
        if not _number(factor) or factor <= 0:
            raise SceneError(f"sim.yaml `mass_scale.{role}`: {factor!r} is not a number > 0")
    payload = p.get("payload") or {}
    if "mass_kg" in payload and (not _number(payload["mass_kg"]) or payload["mass_kg"] < 0):
        raise SceneError(f"sim.yaml `payload.mass_kg`: {payload['mass_kg']!r} is not a number >= 0")
    rest = seat["thigh_rest_m"]
    thigh = next(link for link in tree if link.name == "l_knee").pos[0]
    room = SEAT_HALF[0] - kin.HIP_X  # from the hip to the seat's front edge
    if not isinstance(rest, list) or not all(
            _number(x) and 0 <= x <= min(room, thigh)
            for x in rest):
        raise SceneError(f"sim.yaml `seat.thigh_rest_m`: {rest!r} is not a list of distances "
                         f"along the thigh from the hip, each from 0 to {min(room, thigh):.2f} m "
                         "(where the thigh is over the seat)")
    return seat


def _number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) \
        and math.isfinite(value)


def _pelvis_joints(params: dict) -> str:
    """The pelvis's freedom on the seat; on a cushion it may sink as deep as the foam goes."""
    depth = _cushion_depth(params.get("cushion"))
    if not depth:
        return PELVIS_JOINTS
    # it sinks as deep as the foam goes, and rolls about where the buttocks touch the foam
    # (a roll about a higher axis would drag the buttocks sideways over the foam)
    return (PELVIS_JOINTS.replace('range="-0.02 0.05"', f'range="{-0.02 - depth:.4f} 0.05"')
            .replace('axis="1 0 0"', f'pos="0 0 {-kin.PELVIS_Z + SEAT_HALF[2]:.3f}" axis="1 0 0"'))


def _cushion_depth(cushion: dict | None) -> float:
    """How deep the seat's foam cushion lets a buttock sink (m); 0: none (a rigid seat)."""
    if not cushion or not cushion.get("stiffness_n_per_m"):
        return 0.0
    return float(cushion["depth_m"])


def _cushion(cushion: dict | None, weight_n: float) -> str:
    """A viscoelastic foam cushion on the seat: under each buttock a strip of foam beneath
    each row of its FSR pads (inner, outer: the foam gives locally across the seat, while a
    strip is stiff fore and aft; a thigh rests on whichever is under it), each a spring in parallel with a dashpot (time constant
    `creep_s`, the foam's creep); `stiffness_n_per_m` is a whole buttock's, `depth_m` the
    foam's thickness. Its free height is the sink under half the robot's weight per buttock,
    so that the loaded foam holds the buttocks where the rigid seat does; under an
    off-centre load the loaded side sinks further over seconds and the pelvis rolls toward
    it. Nothing when its stiffness is 0."""
    depth = _cushion_depth(cushion)
    if not depth:
        return ""
    rows = sorted({abs(y) for _, y in kin.BUTTOCK_PADS})
    k = float(cushion["stiffness_n_per_m"]) / len(rows)  # one strip's
    damping = k * float(cushion["creep_s"])
    free = min(weight_n / 2 / len(rows) / k, depth)  # the unloaded top above the loaded one
    out = ""
    for side, sy in (("l", 1), ("r", -1)):
        for i, y in enumerate(rows):
            # armature: the strip's inertia for the solver; without it MuJoCo softens the
            # contact with a near-massless body and the robot bounces on it
            out += (f'\n        <body name="{side}_cushion{i}" pos="0 {sy * y:.3f} 0">'
                    f'<joint name="{side}_cushion{i}" type="slide" axis="0 0 1" '
                    f'range="{free - depth:.4f} {free:.4f}" springref="{free:.4f}" '
                    f'stiffness="{_num(k)}" damping="{_num(damping)}" armature="10"/>'
                    f'<geom name="{side}_cushion{i}" type="box" pos="0 0 0.02" '
                    f'size="0.2 0.024 0.005" mass="0.1" rgba="0.35 0.35 0.65 1"/></body>')
    return out


def _bodies(robot, tree, params: dict, angle) -> str:
    """The robot's bodies, as the kinematic model's tree has them (parents first)."""
    points: dict[int, str] = {}
    for name, point in (robot.body.points or {}).items():
        if point.link != "com":
            i = next(k for k, link in enumerate(tree) if link.name == point.link)
            points[i] = points.get(i, "") + (f'<site name="point_{name}" class="point" '
                                             f'pos="{_vec(point.at)}"/>')

    def body(i: int, indent: str) -> str:
        link = tree[i]
        pos = f' pos="{_vec(link.pos)}"' if any(link.pos) else ""
        joint = (_joint(robot, link.joint, link.axis, angle) if link.joint
                 else _pelvis_joints(params) if link.parent < 0 else "")
        inner = "".join(body(k, indent + "  ") for k, child in enumerate(tree)
                        if child.parent == i)
        return (f'\n{indent}<body name="{link.name}"{pos}>{joint}'
                f'{_shapes(link, params)}{points.get(i, "")}{inner}\n{indent}</body>')

    return "".join(body(i, "        ") for i, link in enumerate(tree) if link.parent < 0)


def scene_xml(robot, params: dict | None = None) -> str:
    """The MJCF text of the scene."""
    if robot.body is None:
        raise SceneError(f"robot `{robot.name}` has no `body` section: the simulator needs "
                         "its link masses and lengths")
    try:
        tree = kin.links(robot)
    except kin.KinematicsError as err:
        raise SceneError(str(err)) from None
    if sum(link.parent < 0 for link in tree) != 1:
        raise SceneError("the scene seats one body, the pelvis, on the chair")
    p = params or load_params()
    rad = math.radians if robot.angle_unit == "deg" else float
    f = p["friction"]
    c = p["chair"]
    casters = "".join(
        f'<geom name="caster{i}" class="caster" pos="{c["caster_radius_m"] * math.cos(2 * math.pi * i / c["casters"]):.4f} '
        f'{c["caster_radius_m"] * math.sin(2 * math.pi * i / c["casters"]):.4f} -0.075"/>'
        for i in range(c["casters"]))
    seat = _checked_seat(p, tree)
    skin = f' solref="{_num(seat["skin_s"])} 1"' if seat["skin_s"] else ""
    sole = f' solref="{_num(seat["sole_s"])} 1"' if seat["sole_s"] else ""
    # the foam is made for the robot as described: a heavier one (mass_scale, a payload)
    # sinks deeper into it
    weight = -GRAVITY * sum(kg for link in tree for _, kg in link.masses)
    cushion = _cushion(p.get("cushion"), weight)
    rows = sorted({abs(y) for _, y in kin.BUTTOCK_PADS})  # a pad's strip of the cushion
    rests = [(f"{side}_butt{i}", f"{side}_cushion{rows.index(abs(y))}" if cushion else "seat_top")
             for side in "lr" for i, (_, y) in enumerate(kin.BUTTOCK_PADS)]
    rests += [(f"{side}_thigh{i}", under) for side in "lr"
              for i in range(len(seat["thigh_rest_m"]))
              for under in ([f"{side}_cushion{k}" for k in range(len(rows))] if cushion
                            else ["seat_top"])]
    pairs = "".join(f'<pair geom1="{pad}" geom2="{under}"{skin} '
                    f'friction="{f["buttock"]} {f["buttock"]} 0.005 0.0001 0.0001"/>'
                    for pad, under in rests)
    g = p["gains"]
    actuators = "".join(
        f'<position name="a_{link.joint}" joint="{link.joint}" '
        f'kp="{g[_group(link.joint)]["kp"]}" forcerange="-300 300"/>'
        for link in tree if link.joint)
    sensors = "".join(f'<touch name="{side}_lc{i}" site="{side}_lc{i}"/>'
                      for side in "lr" for i in range(len(kin.FOOT_PADS)))
    sensors += "".join(f'<touch name="{side}_fsr{i}" site="{side}_fsr{i}"/>'
                       for side in "lr" for i in range(len(kin.BUTTOCK_PADS)))
    return f"""<mujoco model="{robot.name}_seated">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="{p['timestep_s']}" integrator="implicitfast" cone="elliptic" impratio="10"/>
  <visual><global offwidth="800" offheight="600"/><headlight ambient="0.35 0.35 0.35"/></visual>
  <asset>
    <texture name="sky" type="skybox" builtin="gradient" rgb1="0.75 0.82 0.9" rgb2="0.95 0.95 0.95" width="64" height="64"/>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.86 0.86 0.82" rgb2="0.72 0.72 0.68" width="256" height="256"/>
    <material name="floor" texture="grid" texrepeat="20 20"/>
  </asset>
  <default>
    <geom contype="0" conaffinity="0" density="0"/>
    <default class="vis"><geom rgba="0.7 0.7 0.8 1"/></default>
    <default class="pad"><geom type="sphere" size="0.01" contype="1" conaffinity="1" priority="1" friction="{f['foot']} 0.005 0.0001"{sole} rgba="1 0.3 0.3 1"/></default>
    <default class="caster"><geom type="sphere" size="0.025" contype="1" conaffinity="1" priority="1" friction="{f['caster']} 0.005 0.0001" mass="0.1" rgba="0.2 0.2 0.2 1"/></default>
    <default class="butt"><geom type="sphere" size="0.02" rgba="1 0.6 0.2 1"/></default>
    <default class="lc"><site type="sphere" size="0.016" rgba="0 1 0 0.3"/></default>
    <default class="fsr"><site type="sphere" size="0.026" rgba="0 0 1 0.3"/></default>
    <default class="point"><site type="sphere" size="0.01" group="4" rgba="1 0 1 0.5"/></default>
    <default class="hip"><joint damping="{g['hip']['kd']}" armature="0.02"/></default>
    <default class="knee"><joint damping="{g['knee']['kd']}" armature="0.02"/></default>
    <default class="torso"><joint damping="{g['torso']['kd']}" armature="0.05"/></default>
  </default>
  <worldbody>
    <light pos="0 0 3"/>
    <geom name="floor" type="plane" size="5 5 0.1" contype="1" conaffinity="1" friction="{f['floor']} 0.005 0.0001" material="floor"/>
    <body name="chair_base" pos="0 0 0.1">
      <freejoint name="chair_free"/>
      <site name="chair_ref"/>
      <geom class="vis" type="cylinder" size="0.3 0.02" pos="0 0 -0.03" mass="{c['base_mass']}"/>
      <geom class="vis" type="cylinder" fromto="0 0 0 0 0 {c['seat_height'] - 0.03}" size="0.03" mass="0.5"/>
      {casters}
      <body name="seat" pos="0 0 {c['seat_height']}">
        <joint name="swivel" type="hinge" axis="0 0 1" damping="2" frictionloss="1"/>
        <geom name="seat_top" type="box" size="{_vec(SEAT_HALF)}" mass="{c['seat_mass']}" rgba="0.3 0.3 0.6 1"/>{cushion}{_bodies(robot, tree, p, rad)}
      </body>
    </body>
  </worldbody>
  <contact>{pairs}</contact>
  <actuator>{actuators}</actuator>
  <sensor>{sensors}</sensor>
</mujoco>
"""


def _group(joint: str) -> str:
    return "torso" if joint.startswith("T") else "knee" if joint[1] == "K" else "hip"


def _payload(payload: dict | None) -> str:
    """A load carried on the torso (a bag), off-centre: the asymmetry the balancer must remove."""
    if not payload or not payload.get("mass_kg"):
        return ""
    x, y, z = payload["pos_m"]
    return (f'<geom name="payload" type="box" pos="{x} {y} {z}" size="0.06 0.04 0.08" '
            f'mass="{payload["mass_kg"]}" rgba="0.6 0.4 0.2 1"/>')
