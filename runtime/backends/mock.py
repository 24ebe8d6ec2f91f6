"""The mock robot: a deterministic quasi-static model of the seated robot on a caster chair.

Built from mechanisms (the README, "The mock robot"), never from motion or state names: a motion a
user writes behaves as the model says it should.

- Foot load, per leg: the feet carry `load_n` upright, shared by how much each is down;
  leaning forward adds to it; extending a knee (its foot swings forward and up) takes
  from that foot's load; raising a thigh above level takes that foot off the floor, its
  share moving to the other foot; pushing a planted foot's thigh down past where it holds
  the sole at its seated height presses it into the floor, lifting that side of the
  pelvis: the foot takes up to `press_max_n` more, less what leaning back has lifted it
  off the floor. That angle is level with the knee at
  90 deg and lower with the knee extended (the kinematic model, `seatedwalk_dsl.kinematics`,
  says how much: IK reaching a foot forward at its height lowers the thigh without
  pressing). (The paper's motions move the knees together and never push a thigh past
  level: for them this is the model of both feet together.)
- Chair travel: a foot on the floor that moves relative to the chair (the knee turning)
  drags the chair the other way, by the share of its travel its grip allows. Pulling
  (knee flexing) relies on friction and needs load; pushing (knee extending) wedges the
  shank and grips with little load. Below the load the foot slips.
- Swivel: a planted leg's hip roll turns the swivel seat.
- Buttocks: each side's FSR sum falls as the feet take weight, shifts with torso roll
  and with a lifted foot, and with the body's sideways creep on the seat, which grows
  with the distance travelled unless the torso roll walks it back. Past
  `fall_limit_raw` of imbalance the robot falls: the sensors report a fault.

Parameters: `mock.yaml` beside this file (or any file with the same keys).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Sequence


from seatedwalk_dsl import kinematics

from ..protocols import Actuators, Pose, Sensors, Snapshot
from ..params import load_params as _load


def load_params(path: Path | None = None) -> dict:
    return _load("mock.yaml", path)


def _clamp(x: float, lo: float, hi: float) -> float:
    return lo if x < lo else hi if x > hi else x


def _grip(load: float, mode: dict) -> float:
    return _clamp((load - mode["min_load_n"]) / mode["band_n"], 0.0, 1.0)




class MockRobot:
    """The `mock` backend. `clock` stamps snapshots; `seed` turns on sensor noise."""

    name = "mock"

    def __init__(self, robot, clock, params: dict | None = None, seed: int | None = None):
        self.robot = robot
        self.clock = clock
        self.p = params or load_params()
        self.joint_names = tuple(robot.joints)
        self.sensor_names = tuple(robot.sensors)
        self._j = {name: i for i, name in enumerate(self.joint_names)}
        self.cmd = [j.default for j in robot.joints.values()]
        self.x = self.y = self.yaw = 0.0
        self.creep = 0.0  # the body's sideways offset on the seat, as buttock imbalance (raw)
        self.fallen: str | None = None
        self._rng = None
        if seed is not None:
            import numpy as np

            self._rng = np.random.default_rng(seed)
        self.fsr_floor = 4 * robot.fsr.normalise(0)
        self.sensors = Sensors(self.sensor_names, self.snapshot)
        self.actuators = Actuators(self.joint_names, self.command)
        self._units = [robot.sensors[n].unit for n in self.sensor_names]
        self._soles = self._sole_geometry(robot)

    # -- the model ----------------------------------------------------------------

    def _angle(self, cmd, name: str) -> float:
        return cmd[self._j[name]]

    def _sole_geometry(self, robot):
        """Per leg, what `_level` needs: the sole's point solver, the hip pitch's zero and the
        sole's height below the hip when seated; None without a kinematic model of the feet
        (the thigh's level is then the height that presses)."""
        points = robot.body.points if robot.body is not None else {}
        if "lfoot" not in points or "rfoot" not in points:
            return None
        model = kinematics.model(robot)
        seated = [j.default for j in robot.joints.values()]
        soles = {}
        for side in "lr":
            solver = model.solver(f"{side}foot", "z")
            hip = model.lindex[f"{side}_thigh"]
            zero = robot.body.zero.get(f"{side}H-p", 0.0)
            soles[side] = (model, solver, hip, zero, None)
            soles[side] = (model, solver, hip, zero, self._sole(soles[side], seated, side)[1])
        return soles

    def _sole(self, geometry, cmd, side) -> tuple[float, float]:
        """The sole's (forward, down) offset from the hip joint with the thigh at its zero."""
        model, solver, hip, zero, _ = geometry
        q = list(cmd)
        for joint, value in (("H-y", 0.0), ("H-r", 0.0), ("H-p", zero)):
            q[self._j[side + joint]] = value
        frames = model.frames(q)
        sole = solver.position(q)
        origin = frames[hip][1]
        return sole[0] - origin[0], sole[2] - origin[2]

    def _level(self, cmd, side: str) -> float:
        """The hip pitch below which the thigh presses the planted foot: the one that holds
        the sole at its seated height for the leg's knee, never above level."""
        level = self.p["feet"]["thigh_level_deg"]
        if self._soles is None:
            return level
        model, _, _, zero, seated_down = geometry = self._soles[side]
        forward, down = self._sole(geometry, cmd, side)
        reach = math.hypot(forward, down)
        if reach < 1e-6:  # a "sole" at the hip (a description of its own): no leg to turn
            return level
        # the turn a of (forward, down) about the hip's y axis that brings its height back to
        # seated_down: -sin(a) forward + cos(a) down = reach cos(a + phi)
        phi = math.atan2(forward, down)
        a = math.acos(_clamp(seated_down / reach, -1.0, 1.0)) - phi
        return max(level, zero + a / model.unit)

    def foot_loads(self, cmd) -> tuple[float, float]:
        f = self.p["feet"]
        a = lambda n: self._angle(cmd, n)  # noqa: E731
        lean = f["load_n"] + f["lean_n_per_deg"] * a("T-p")  # both feet, knees at knee_ref
        contact, pressed = [], []
        for side, hip in (("l", "lH-p"), ("r", "rH-p")):
            lift = max(0.0, f["thigh_level_deg"] - a(hip))
            contact.append(_clamp(1.0 - lift / f["lift_range_deg"], 0.0, 1.0))
            below = a(hip) > f["thigh_level_deg"]  # only then may the thigh press
            pressed.append(max(0.0, a(hip) - self._level(cmd, side)) if below else 0.0)
        both = contact[0] + contact[1]
        if both == 0.0:
            return 0.0, 0.0
        # the feet share the load by how much each is down; a lifted foot's share
        # goes to the other, until neither is down
        loads = []
        for down, knee, press in zip(contact, ("lK-p", "rK-p"), pressed):
            # what the feet would carry were both knees like this leg's (below 0: leaning
            # back has lifted them that far off the floor); this foot's share
            own = lean - f["knee_n_per_deg"] * (f["knee_ref_deg"] - a(knee))
            pressing = min(f["press_max_n"], f["press_n_per_deg"] * press)
            # a pressed foot first takes up the lift of the lean (press 0: as ever)
            loads.append(max(0.0, own * min(1.0, both) * down / both + pressing) if pressing
                         else max(0.0, own) * min(1.0, both) * down / both)
        return loads[0], loads[1]

    def noise_free(self, joints: dict[str, float]) -> dict[str, float]:
        """The loadcells' readings without noise at the commanded posture `joints` (by
        name, as a log records them). The FSRs also depend on the body's creep on the
        seat, which the posture does not say: they are left out."""
        left, right = self.foot_loads([joints[name] for name in self.joint_names])
        return {"F_lfoot": left, "F_rfoot": right}

    def _foot_x(self, cmd, knee: str) -> float:
        f = self.p["feet"]
        return f["shank_m"] * math.sin(math.radians(f["knee_ref_deg"] - self._angle(cmd, knee)))

    def buttocks(self, cmd, loads) -> tuple[float, float]:
        b = self.p["buttocks"]
        lean = self.creep - b["roll_raw_per_deg"] * self._angle(cmd, "T-r")
        asym = b["foot_asym_raw_per_n"] * (loads[1] - loads[0])
        unload = b["unload_raw_per_n"] * (loads[0] + loads[1]) / 2
        left = _clamp(b["side_raw"] - unload + lean + asym / 2, self.fsr_floor, 4.0)
        right = _clamp(b["side_raw"] - unload - lean - asym / 2, self.fsr_floor, 4.0)
        return left, right

    def command(self, angles: Sequence[float]) -> None:
        if self.fallen:
            return
        old, new = self.cmd, list(angles)
        loads = self.foot_loads(new)
        t = self.p["traction"]
        dx = 0.0
        for knee, load in (("lK-p", loads[0]), ("rK-p", loads[1])):
            travel = self._foot_x(new, knee) - self._foot_x(old, knee)
            mode = t["pull"] if travel < 0 else t["push"]
            dx -= _grip(load, mode) * travel / 2
        roll_l = self._angle(new, "lH-r") - self._angle(old, "lH-r")
        roll_r = -(self._angle(new, "rH-r") - self._angle(old, "rH-r"))  # outward positive
        dyaw = self.p["swivel_deg_per_deg"] * (_grip(loads[1], t["swivel"]) * roll_r
                                                - _grip(loads[0], t["swivel"]) * roll_l)
        heading = math.radians(self.yaw)
        self.x += dx * math.cos(heading)
        self.y += dx * math.sin(heading)
        self.yaw += dyaw
        d = self.p["drift"]
        self.creep += abs(dx) * (d["raw_per_m"] - d["roll_correction_raw_per_m_per_deg"]
                                 * self._angle(new, "T-r"))
        self.cmd = new
        left, right = self.buttocks(new, loads)
        limit = self.p["buttocks"]["fall_limit_raw"]
        if abs(left - right) > limit:
            self.fallen = (f"fall: buttock imbalance F_lhip - F_rhip = {left - right:+.2f} raw "
                           f"is past {limit} raw (mock robot fell off the chair)")

    def values(self) -> list[float]:
        loads = self.foot_loads(self.cmd)
        left, right = self.buttocks(self.cmd, loads)
        by_name = {"F_lfoot": loads[0], "F_rfoot": loads[1], "F_lhip": left, "F_rhip": right}
        values = [by_name[n] for n in self.sensor_names]
        if self._rng is not None:
            noise = self.p["noise"]
            values = [max(0.0, v + self._rng.normal(0.0, noise.get(u, 0.0)))
                      for v, u in zip(values, self._units)]
        return values

    def snapshot(self) -> Snapshot:
        return Snapshot(self.clock.now(), self.values(), self.fallen)

    # -- the Backend protocol ---------------------------------------------------------

    def pose(self) -> Pose:
        return Pose(self.x, self.y, self.yaw)

    def commanded(self) -> list[float]:
        return list(self.cmd)

    def close(self) -> None:
        pass
