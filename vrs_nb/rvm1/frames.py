"""Where the controller's coordinates sit in the workcell, and the tool length it assumes.

VRS poses are in the workcell frame (the thesis's stationary frame: floor of
the station, Z up the waist axis). The RV-M1 controller reads and reports
``PD``/``WH`` poses in its own frame; ``ControllerFrame`` is the rigid
transform between the two (an offset and a turn about Z), identity by
default, which reproduces the thesis's rvm1.bas. Poses are converted through
their full rotation, so pitch and roll stay right under any offset.

The controller computes the tool point from its tool length ``TL`` (hand
flange to tool point). For its poses to match the simulation, TL must equal
the URDF's: ``tool_length_mm(robot)`` reads it off the robot model, and
``controller_kinematics`` builds the solver a controller with another TL uses.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from ..kinematics import ClosedFormIK
from ..pose import Pose, pose_from_transform, transform_from_pose
from ..units import deg_to_rad, m_to_mm

ON_AXIS_HEADING = math.pi / 2  # [rad] heading assumed for a pose on the Z axis (the arm along +Y)


@dataclass(frozen=True)
class ControllerFrame:
    """The controller's frame seen from the workcell frame.

    Attributes:
        x, y, z: the controller frame's origin in the workcell [mm].
        yaw: the turn of its axes about the workcell Z axis [deg].
    """

    x: float = 0.0
    y: float = 0.0
    z: float = 0.0
    yaw: float = 0.0

    @property
    def is_identity(self) -> bool:
        return self.x == self.y == self.z == self.yaw == 0.0

    def _rotation(self) -> np.ndarray:
        c, s = math.cos(deg_to_rad(self.yaw)), math.sin(deg_to_rad(self.yaw))
        return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])

    def to_controller(self, pose: Pose) -> Pose:
        """A workcell pose [mm, deg] in the controller's frame."""
        if self.is_identity:
            return pose
        rotation, position = transform_from_pose(pose, ON_AXIS_HEADING)
        turn = self._rotation().T
        moved = turn @ (np.asarray(position) - (self.x, self.y, self.z))
        return pose_from_transform(turn @ np.asarray(rotation), moved, ON_AXIS_HEADING - deg_to_rad(self.yaw))

    def to_workcell(self, pose: Pose) -> Pose:
        """A controller pose [mm, deg] in the workcell frame."""
        if self.is_identity:
            return pose
        rotation, position = transform_from_pose(pose, ON_AXIS_HEADING - deg_to_rad(self.yaw))
        turn = self._rotation()
        moved = turn @ np.asarray(position) + (self.x, self.y, self.z)
        return pose_from_transform(turn @ np.asarray(rotation), moved, ON_AXIS_HEADING)


def flange_offset_mm(robot) -> float:
    """Wrist-pitch axis to hand flange [mm]: the placement of the roll joint in the URDF."""
    placement = robot.model.jointPlacements[robot.model.getJointId("roll")]
    return float(m_to_mm(np.linalg.norm(placement.translation)))


def tool_length_mm(robot) -> float:
    """The tool length ``TL`` [mm] (hand flange to tool point) of the robot model."""
    return robot.kinematics.geometry.hand - flange_offset_mm(robot)


def controller_kinematics(robot, tool_length: float) -> ClosedFormIK:
    """Kinematics of a controller set to ``TL tool_length`` [mm] on this arm."""
    if abs(tool_length - tool_length_mm(robot)) < 1e-9:
        return robot.kinematics
    geometry = dataclasses.replace(robot.kinematics.geometry, hand=flange_offset_mm(robot) + tool_length)
    return ClosedFormIK(geometry)
