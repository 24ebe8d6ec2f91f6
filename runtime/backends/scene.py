"""The MuJoCo scene of the seated robot on a caster chair, generated from the robot description.

One source of truth: joints, their limits and names, link masses and lengths come from
the description (its `body` section); the chair, contacts and servo gains from
`sim.yaml`. The torso is `T-r -> T-p -> T-y`; each leg `H-y -> H-r -> H-p -> K-p -> K-y`
(yaw before roll, or roll and yaw lock together when seated). A joint's scene angle is
its description angle minus its `body.zero` (thigh horizontal at H-p = -90 deg, shank
vertical at K-p = 90 deg). Touch sensors stand for the 4 loadcells under each foot and the
4 FSRs under each buttock; the buttock-seat contacts are explicit pairs (MuJoCo ignores
contacts between a body and its parent).
"""

from __future__ import annotations

import math
from pathlib import Path

from ..params import load_params as _load


TORSO = ("T-r", "T-p", "T-y")
LEG = ("H-y", "H-r", "H-p", "K-p", "K-y")
AXES = {"r": "1 0 0", "p": "0 1 0", "y": "0 0 1"}
FOOT_PADS = ((0.13, 0.04), (0.13, -0.04), (-0.05, 0.04), (-0.05, -0.04))
BUTTOCK_PADS = ((0.03, 0.06), (0.03, 0.11), (-0.05, 0.06), (-0.05, 0.11))


def load_params(path: Path | None = None) -> dict:
    return _load("sim.yaml", path)


class SceneError(Exception):
    pass


def _joint(robot, name: str, group: str, angle) -> str:
    if name not in robot.joints:
        raise SceneError(f"the scene needs joint `{name}`; the robot has none")
    j = robot.joints[name]
    zero = robot.body.zero.get(name, 0.0)
    lo, hi = angle(j.lower - zero), angle(j.upper - zero)
    return (f'<joint name="{name}" axis="{AXES[name[-1]]}" class="{group}" '
            f'range="{lo:.5f} {hi:.5f}"/>')


def scene_xml(robot, params: dict | None = None) -> str:
    """The MJCF text of the scene."""
    if robot.body is None:
        raise SceneError(f"robot `{robot.name}` has no `body` section: the simulator needs "
                         "its link masses and lengths")
    p = params or load_params()
    rad = math.radians if robot.angle_unit == "deg" else float
    m, length = robot.body.masses, robot.body.lengths
    f = p["friction"]
    legs = ""
    for side, sy in (("l", 1), ("r", -1)):
        j = {n: _joint(robot, side + n, "hip" if n.startswith("H") else "knee", rad) for n in LEG}
        pads = "".join(f'<geom name="{side}_pad{i}" class="pad" pos="{x} {y} -0.045"/>'
                       f'<site name="{side}_lc{i}" class="lc" pos="{x} {y} -0.045"/>'
                       for i, (x, y) in enumerate(FOOT_PADS))
        legs += f"""
        <body name="{side}_hip_yaw" pos="0.02 {sy * length['hip_spacing'] / 2:.4f} 0.06">
          <inertial pos="0 0 0" mass="0.05" diaginertia="1e-4 1e-4 1e-4"/>{j['H-y']}
          <body name="{side}_hip_roll"><inertial pos="0 0 0" mass="0.05" diaginertia="1e-4 1e-4 1e-4"/>{j['H-r']}
            <body name="{side}_thigh">{j['H-p']}
              <geom class="vis" type="capsule" fromto="0 0 0 {length['thigh']} 0 0" size="0.045" mass="{m['thigh']}"/>
              <body name="{side}_knee" pos="{length['thigh']} 0 0"><inertial pos="0 0 0" mass="0.05" diaginertia="1e-4 1e-4 1e-4"/>{j['K-p']}
                <body name="{side}_shank">{j['K-y']}
                  <geom class="vis" type="capsule" fromto="0 0 0 0 0 -{length['shank']}" size="0.04" mass="{m['shank']}"/>
                  <body name="{side}_foot" pos="0 0 -{length['shank']}">
                    <geom class="vis" type="box" pos="0.04 0 -0.03" size="0.1 0.05 0.015" mass="{m['foot']}"/>{pads}
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>"""
    c = p["chair"]
    casters = "".join(
        f'<geom name="caster{i}" class="caster" pos="{c["caster_radius_m"] * math.cos(2 * math.pi * i / c["casters"]):.4f} '
        f'{c["caster_radius_m"] * math.sin(2 * math.pi * i / c["casters"]):.4f} -0.075"/>'
        for i in range(c["casters"]))
    buttocks, pairs = "", ""
    for side, sy in (("l", 1), ("r", -1)):
        for i, (x, y) in enumerate(BUTTOCK_PADS):
            buttocks += (f'<geom name="{side}_butt{i}" class="butt" pos="{x} {y * sy} 0"/>'
                         f'<site name="{side}_fsr{i}" class="fsr" pos="{x} {y * sy} 0"/>')
            pairs += (f'<pair geom1="{side}_butt{i}" geom2="seat_top" '
                      f'friction="{f["buttock"]} {f["buttock"]} 0.005 0.0001 0.0001"/>')
    torso = {n: _joint(robot, n, "torso", rad) for n in TORSO}
    g = p["gains"]
    actuators = "".join(
        f'<position name="a_{name}" joint="{name}" kp="{g[_group(name)]["kp"]}" '
        f'forcerange="-300 300"/>' for name in (*TORSO, *(s + n for s in "lr" for n in LEG)))
    sensors = "".join(f'<touch name="{side}_lc{i}" site="{side}_lc{i}"/>'
                      for side in "lr" for i in range(4))
    sensors += "".join(f'<touch name="{side}_fsr{i}" site="{side}_fsr{i}"/>'
                       for side in "lr" for i in range(4))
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
    <default class="pad"><geom type="sphere" size="0.01" contype="1" conaffinity="1" priority="1" friction="{f['foot']} 0.005 0.0001" mass="0.01" rgba="1 0.3 0.3 1"/></default>
    <default class="caster"><geom type="sphere" size="0.025" contype="1" conaffinity="1" priority="1" friction="{f['caster']} 0.005 0.0001" mass="0.1" rgba="0.2 0.2 0.2 1"/></default>
    <default class="butt"><geom type="sphere" size="0.02" mass="0.01" rgba="1 0.6 0.2 1"/></default>
    <default class="lc"><site type="sphere" size="0.016" rgba="0 1 0 0.3"/></default>
    <default class="fsr"><site type="sphere" size="0.026" rgba="0 0 1 0.3"/></default>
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
        <geom name="seat_top" type="box" size="0.22 0.22 0.025" mass="{c['seat_mass']}" rgba="0.3 0.3 0.6 1"/>
        <body name="pelvis" pos="0 0 0.045">
          <joint name="pelvis_z" type="slide" axis="0 0 1" range="-0.02 0.05" damping="20"/>
          <joint name="pelvis_pitch" type="hinge" axis="0 1 0" range="-0.2 0.2" damping="5"/>
          <joint name="pelvis_roll" type="hinge" axis="1 0 0" range="-0.2 0.2" damping="5"/>
          <geom class="vis" type="box" pos="0 0 0.07" size="0.08 0.14 0.05" mass="{m['pelvis']}"/>
          {buttocks}
          <body name="torso_roll" pos="0 0 0.12"><inertial pos="0 0 0" mass="0.05" diaginertia="1e-4 1e-4 1e-4"/>{torso['T-r']}
            <body name="torso_pitch"><inertial pos="0 0 0" mass="0.05" diaginertia="1e-4 1e-4 1e-4"/>{torso['T-p']}
              <body name="torso">{torso['T-y']}
                <geom class="vis" type="capsule" fromto="0 0 0 0 0 {length['torso_com'] - 0.2:.3f}" size="0.04"/>
                <geom class="vis" type="box" pos="0 0 {length['torso_com']}" size="0.1 0.16 0.2" mass="{m['torso']}"/>{_payload(p.get("payload"))}
              </body>
            </body>
          </body>{legs}
        </body>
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
