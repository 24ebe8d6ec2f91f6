"""The robot drawn for `/robot/scene`: the description's forward kinematics
(`seatedwalk_dsl.kinematics`) at a tick's commanded posture, one entity per link and per
named point, and the chair (its seat, post and footprint), all in frame `chair`."""

from __future__ import annotations

import math

from seatedwalk_dsl import kinematics

from .schemas import CHAIR

# Drawing only (the description has no seat): the seat cushion, its post, line widths.
SEAT_DIAMETER, SEAT_THICKNESS, POST_DIAMETER = 0.40, 0.03, 0.05
LINK_WIDTH, JOINT_DIAMETER, POINT_DIAMETER, COM_DIAMETER = 0.03, 0.045, 0.03, 0.06
SOLE_BELOW_PADS = 0.01  # the floor below the foot pads' centres (kinematics.PAD_Z)
GREY, LEFT, RIGHT = (0.72, 0.72, 0.76, 1.0), (0.25, 0.55, 0.95, 1.0), (0.95, 0.40, 0.30, 1.0)
JOINT, POINT, COM = (0.15, 0.15, 0.18, 1.0), (0.95, 0.85, 0.2, 1.0), (1.0, 0.55, 0.0, 1.0)
SEAT, FOOTPRINT = (0.30, 0.30, 0.32, 0.85), (0.20, 0.65, 0.35, 0.18)


class Scene:
    """The robot (`robot`, a RobotDescription, or None: the chair alone) as
    `foxglove.SceneUpdate`s made with `messages` (`foxglove.messages`); what every scene
    shares (colours, sizes, the chair's primitives) made once."""

    def __init__(self, messages, robot):
        self.m = messages
        self.robot = robot
        self._model = None
        if robot is not None:
            try:
                self._model = kinematics.Model(robot)
            except kinematics.KinematicsError:
                self._model = None  # a robot without a body: the chair alone
        self.radius = float(robot.chair.radius_m) if robot is not None else None
        self.seat_height = self._seat_height()
        self._drawing()

    def _seat_height(self) -> float:
        """The seat above the floor: the soles' depth below it at the seated posture."""
        if self._model is None:
            return 0.0
        seated = {name: joint.default for name, joint in self.robot.joints.items()}
        frames = self._model.frames(self._model.vector(seated))
        lowest = min(p[2] for _, p in frames)
        return -(lowest + kinematics.PAD_Z - SOLE_BELOW_PADS)

    def points(self, joints: dict) -> tuple[list, list]:
        """(each link's (origin, parent's origin), each named point's (position, its link's
        origin or None for the centre of mass)) at the commanded posture, seat frame."""
        model = self._model
        frames = model.frames(model.vector(joints))
        links = [(p, frames[k.parent][1] if k.parent >= 0 else (0.0, 0.0, 0.0))
                 for k, (_, p) in zip(model.links, frames)]
        named = []
        for name, point in model.points.items():
            total, acc = 0.0, [0.0, 0.0, 0.0]
            for index, at, weight in model.weights(name):
                (c0, c1, c2), p = frames[index]
                for i in range(3):
                    acc[i] += weight * (p[i] + c0[i] * at[0] + c1[i] * at[1] + c2[i] * at[2])
                total += weight
            where = tuple(a / total for a in acc)
            named.append((name, where, None if point.link == "com"
                          else frames[model.lindex[point.link]][1]))
        return links, named

    def _color(self, c):
        color = self._colors.get(c)
        if color is None:
            color = self._colors[c] = self.m.Color(r=c[0], g=c[1], b=c[2], a=c[3])
        return color

    def _at(self, p):
        m = self.m
        return m.Pose(position=m.Vector3(x=p[0], y=p[1], z=p[2]), orientation=self._upright)

    def update(self, record: dict, when):
        """The robot at the record's commanded posture and the chair, in frame `chair`,
        stamped `when` (a `Timestamp`)."""
        m = self.m
        color, at, sizes = self._color, self._at, self._sizes
        line_type, origin = m.LinePrimitiveLineType.LineStrip, self._origin

        def sphere(p, size, c):
            return m.SpherePrimitive(pose=at(p), size=sizes[size], color=color(c))

        def line(a, b, c):
            return m.LinePrimitive(type=line_type, pose=origin, thickness=LINK_WIDTH,
                                   scale_invariant=False, color=color(c),
                                   points=[m.Point3(x=a[0], y=a[1], z=a[2]),
                                           m.Point3(x=b[0], y=b[1], z=b[2])])

        def entity(name, **parts):
            return m.SceneEntity(timestamp=when, frame_id=CHAIR, id=name, frame_locked=True,
                                 **parts)

        entities = [entity("chair", cylinders=self._chair)]
        joints = record.get("joints")
        if self._model is not None and joints:
            try:
                links, named = self.points(joints)
            except (KeyError, TypeError, ValueError):
                links, named = [], []  # a record without every joint: no posture to draw
            for link, (p, parent) in zip(self._model.links, links):
                c = LEFT if link.name.startswith("l_") else \
                    RIGHT if link.name.startswith("r_") else GREY
                lines = [line(parent, p, c)] if math.dist(p, parent) > 1e-6 else []
                entities.append(entity(link.name, lines=lines,
                                       spheres=[sphere(p, JOINT_DIAMETER, JOINT)]))
            for name, p, base in named:
                if base is None:
                    entities.append(entity(f"point/{name}",
                                           spheres=[sphere(p, COM_DIAMETER, COM)]))
                else:
                    entities.append(entity(f"point/{name}", lines=[line(base, p, POINT)],
                                           spheres=[sphere(p, POINT_DIAMETER, POINT)]))
        return m.SceneUpdate(entities=entities)

    def _drawing(self) -> None:
        """What every scene shares: colours, sizes, the chair's primitives."""
        m = self.m
        self._colors: dict = {}
        self._upright = m.Quaternion(x=0.0, y=0.0, z=0.0, w=1.0)
        self._origin = self._at((0.0, 0.0, 0.0))
        self._sizes = {d: m.Vector3(x=d, y=d, z=d)
                       for d in (JOINT_DIAMETER, POINT_DIAMETER, COM_DIAMETER)}
        h, color = self.seat_height, self._color
        parts = [m.CylinderPrimitive(
            pose=self._at((0.0, 0.0, -SEAT_THICKNESS / 2)), color=color(SEAT),
            size=m.Vector3(x=SEAT_DIAMETER, y=SEAT_DIAMETER, z=SEAT_THICKNESS))]
        if h > SEAT_THICKNESS:
            parts.append(m.CylinderPrimitive(
                pose=self._at((0.0, 0.0, -(h + SEAT_THICKNESS) / 2)), color=color(SEAT),
                size=m.Vector3(x=POST_DIAMETER, y=POST_DIAMETER, z=h - SEAT_THICKNESS)))
        if self.radius:
            parts.append(m.CylinderPrimitive(
                pose=self._at((0.0, 0.0, -h + 0.005)), color=color(FOOTPRINT),
                size=m.Vector3(x=2 * self.radius, y=2 * self.radius, z=0.01)))
        self._chair = parts

