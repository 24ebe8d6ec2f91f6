"""`--robot sim`: the MuJoCo physics backend (`pip install .[sim]`).

The physics runs on the engine's clock: each snapshot first steps the simulation up to
the clock's time, so a tick at the motion's rate sees the physics that happened since
the last one — with the simulated clock as fast as the machine allows, with the wall
clock in real time. Each command's targets are reached by a ramp over one control
period, as a real joint controller would, not by a jump. Foot loadcells are touch sensors
summed per foot (N); each FSR is a touch sensor turned into the 10-bit count a real FSR406
would give and read through the same correction and normalisation as the hardware driver.
The chair pose is the seat's (the base's position, the base's yaw plus the swivel's).
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np

from ..protocols import Actuators, Pose, Sensors, Snapshot
from .scene import SceneError, load_params, scene_xml

SETTLE_CREEP = 0.02  # the foam's damping while the robot settles (8 s of creep in 0.16 s)




class SimBackend:
    name = "sim"

    def __init__(self, robot, clock, params: dict | None = None, settle_s: float = 1.0):
        from .frames import use_offscreen_gl

        use_offscreen_gl()
        try:
            import mujoco  # an optional extra: `pip install .[sim]`
        except ImportError as err:
            raise ImportError(f"--robot sim needs MuJoCo: pip install '.[sim]' ({err})") from None
        except RuntimeError as err:  # e.g. a MUJOCO_GL it does not know
            raise ImportError(f"MuJoCo cannot start: {err}") from None

        self.mujoco = mujoco
        self.robot, self.clock = robot, clock
        self.params = params or load_params()
        try:
            self.model = mujoco.MjModel.from_xml_string(scene_xml(robot, self.params))
        except ValueError as err:  # MuJoCo refuses what the scene's checks let through
            raise SceneError(f"MuJoCo cannot build the scene: {err}") from None
        self.data = mujoco.MjData(self.model)
        self.joint_names = tuple(robot.joints)
        self.sensor_names = tuple(robot.sensors)
        self.rad = math.radians if robot.angle_unit == "deg" else float
        self.zero_rad = np.array([self.rad(robot.body.zero.get(n, 0.0)) for n in self.joint_names])
        self.actuator = np.array([mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_ACTUATOR,
                                                    f"a_{n}") for n in self.joint_names])
        self.touch = {name: self.model.sensor(name).adr[0] for name in
                      [f"{s}_{k}{i}" for s in "lr" for k in ("lc", "fsr") for i in range(4)]}
        self.swivel = self.model.joint("swivel").qposadr[0]
        roll = self.model.joint("pelvis_roll")
        self.roll, self.roll_stop = roll.qposadr[0], 0.95 * float(roll.range[1])
        self.cmd = [j.default for j in robot.joints.values()]
        seated = self._scene_angles(self.cmd)
        self.ramp_t0, self.ramp_s, self.last_command = 0.0, 0.0, None
        self.data.ctrl[self.actuator] = seated
        self._ramp(seated)
        for name, angle in zip(self.joint_names, seated):  # start seated, then let it settle
            self.data.qpos[self.model.joint(name).qposadr[0]] = angle
        mujoco.mj_forward(self.model, self.data)
        self._settle(settle_s)
        self.origin = self.clock.now() - self.data.time  # physics time on the engine's clock
        self.steps = 0
        self.sensors = Sensors(self.sensor_names, self.snapshot)
        self.actuators = Actuators(self.joint_names, self.command)

    def _settle(self, seconds: float) -> None:
        """Let the seated robot come to rest, as one that has sat a while has: the foam's
        creep (seconds) is sped up meanwhile, so that its strips start where their load
        holds them rather than creeping through the motion's first loop."""
        model, step = self.model, self.mujoco.mj_step
        foam = [model.joint(j).dofadr[0] for j in range(model.njnt)
                if "_cushion" in (model.joint(j).name or "")]
        creep = model.dof_damping[foam].copy()
        model.dof_damping[foam] = creep * SETTLE_CREEP
        for _ in range(int(seconds / model.opt.timestep)):
            step(model, self.data)
        model.dof_damping[foam] = creep

    def _advance(self) -> None:
        target = self.clock.now() - self.origin
        dt = self.model.opt.timestep
        step, model, data = self.mujoco.mj_step, self.model, self.data
        ctrl, start, rise, scratch = data.ctrl, self.ramp_from, self.ramp_rise, self.scratch
        steps = 0
        while data.time + dt / 2 <= target:
            if self.ramp_s:  # the target at the end of this step, written in place
                frac = (data.time + dt - self.ramp_t0) / self.ramp_s
                if frac >= 1.0:
                    frac, self.ramp_s = 1.0, 0.0
                np.multiply(rise, frac, out=scratch)
                np.add(start, scratch, out=ctrl)
            step(model, data)
            steps += 1
        self.steps += steps

    def command(self, angles: Sequence[float]) -> None:
        """New servo targets, reached by a linear ramp over one control period.

        Real joint controllers (and muscles) do not jump to a new target; a position servo
        that did would jerk the robot at every tick and shove the chair. The ramp lasts as
        long as the time since the previous command (the engine's period), at most 0.5 s.
        """
        self.cmd = list(angles)
        self._advance()
        now = self.data.time
        period = now - self.last_command if self.last_command is not None else 0.0
        self.last_command = now
        self._ramp(self._scene_angles(angles))
        self.ramp_t0, self.ramp_s = now, min(max(period, self.model.opt.timestep), 0.5)

    def _ramp(self, goal) -> None:
        """A ramp from the servos' targets now to `goal` (in the actuators' order)."""
        self.ramp_from = self.data.ctrl.copy()
        end = self.ramp_from.copy()
        end[self.actuator] = goal
        self.ramp_rise = end - self.ramp_from  # 0 for any actuator the robot does not name
        self.scratch = np.empty_like(end)

    def _scene_angles(self, angles: Sequence[float]):
        """Description angles -> the scene's joint angles (radians, from each link's straight)."""
        return np.array([self.rad(a) for a in angles]) - self.zero_rad

    def _fsr(self, force: float) -> float:
        """One FSR: force -> the count an FSR406 gives -> the hardware driver's normalisation."""
        fsr = self.robot.fsr
        full = self.params["fsr_full_scale_n"]
        if force <= 0:
            return fsr.normalise(0)
        count = round(fsr.adc_max + fsr.divisor * math.log(min(1.0, force / full)))
        return fsr.normalise(max(0, count))

    def values(self) -> dict[str, float]:
        s = self.data.sensordata
        t = self.touch
        return {
            "F_lfoot": float(sum(s[t[f"l_lc{i}"]] for i in range(4))),
            "F_rfoot": float(sum(s[t[f"r_lc{i}"]] for i in range(4))),
            "F_lhip": sum(self._fsr(s[t[f"l_fsr{i}"]]) for i in range(4)),
            "F_rhip": sum(self._fsr(s[t[f"r_fsr{i}"]]) for i in range(4)),
        }

    def snapshot(self) -> Snapshot:
        self._advance()
        values = self.values()
        return Snapshot(self.clock.now(), [values[n] for n in self.sensor_names], self.fallen())

    def fallen(self) -> str | None:
        """A fall: the pelvis rolled on the seat to 95% of the scene's roll stop
        (pelvis_roll's range, 11.5 deg: at 10.9 deg), past which the stop, not the robot's
        buttocks, would hold the body up: the robot is tipping off the chair."""
        roll = float(self.data.qpos[self.roll])
        if not math.isfinite(roll):
            return "the physics diverged (the pelvis's roll is not a number): stopped"
        if abs(roll) < self.roll_stop:
            return None
        return (f"fall: the pelvis rolled {math.degrees(roll):+.1f} deg on the seat, to its "
                "stop (the robot tipped off the chair)")

    def pose(self) -> Pose:
        x, y, _, w, qx, qy, qz = self.data.qpos[:7]
        yaw = math.atan2(2 * (w * qz + qx * qy), 1 - 2 * (qy * qy + qz * qz))
        return Pose(float(x), float(y), math.degrees(yaw + self.data.qpos[self.swivel]))

    def weight_n(self) -> float:
        """The weight the seat and the floor carry from the robot (its bodies on the pelvis)."""
        pelvis = self.model.body("pelvis").id
        mass = sum(self.model.body_mass[b] for b in range(self.model.nbody)
                   if self._under(b, pelvis))
        return mass * -self.model.opt.gravity[2]

    def _under(self, body: int, root: int) -> bool:
        while body > 0:
            if body == root:
                return True
            body = self.model.body_parentid[body]
        return False

    def commanded(self) -> list[float]:
        return list(self.cmd)

    def close(self) -> None:
        pass
