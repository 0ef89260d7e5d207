"""The workcell <-> controller frame transform and the tool length TL."""

from __future__ import annotations

import math

import pytest

from vrs_nb import Pose
from vrs_nb.rvm1.frames import ControllerFrame, controller_kinematics, flange_offset_mm, tool_length_mm


def _close(a: Pose, b: Pose, tol: float = 1e-9) -> bool:
    return all(abs(math.remainder(x - y, 360.0) if i > 2 else x - y) <= tol for i, (x, y) in enumerate(zip(a, b)))


def test_identity_is_the_thesis_frame():
    pose = Pose(350.0, 100.0, 121.0, -90.0, 74.1)
    assert ControllerFrame().to_controller(pose) is pose and ControllerFrame().to_workcell(pose) is pose


def test_height_offset_changes_only_z():
    frame = ControllerFrame(z=300.0)
    assert _close(frame.to_controller(Pose(350.0, 100.0, 121.0, -90.0, 74.1)), Pose(350.0, 100.0, -179.0, -90.0, 74.1))


def test_turn_about_z_keeps_pitch_and_roll():
    # controller X axis along the workcell's +Y: a workcell point (x, y) is at (y, -x) for the controller
    frame = ControllerFrame(yaw=90.0)
    assert _close(frame.to_controller(Pose(350.0, 100.0, 121.0, -30.0, 74.1)), Pose(100.0, -350.0, 121.0, -30.0, 74.1),
                  1e-6)


def test_turn_and_lift_hand_derived():
    # 30 deg turn, origin 100 mm up: (x, y) = (100, 0) -> (100 cos 30, -100 sin 30)
    pose = ControllerFrame(z=100.0, yaw=30.0).to_controller(Pose(100.0, 0.0, 50.0, 10.0, 20.0))
    assert _close(pose, Pose(86.60254037844386, -50.0, -50.0, 10.0, 20.0), 1e-9)


@pytest.mark.parametrize("pose", [Pose(350.0, 100.0, 121.0, -90.0, 74.1), Pose(0.0, 589.0, 300.0, 0.0, 0.0),
                                  Pose(-200.0, 300.0, 250.0, -45.0, -120.0)])
def test_round_trip(pose):
    frame = ControllerFrame(z=300.0, yaw=33.0)
    assert _close(frame.to_workcell(frame.to_controller(pose)), pose, 1e-6)


def test_tool_length_comes_from_the_urdf(robot):
    # docs/RVM1.md: wrist-pitch axis to tool point L4 = 179 = 72 (to the hand flange) + 107 (the hand)
    assert flange_offset_mm(robot) == pytest.approx(72.0)
    assert tool_length_mm(robot) == pytest.approx(107.0)
    assert controller_kinematics(robot, 107.0) is robot.kinematics


def test_other_tool_length_moves_the_tool_point(robot):
    # hand pointing straight down (origin pose): 20 mm more tool is 20 mm lower
    longer = controller_kinematics(robot, 127.0)
    assert longer.fk(robot.origin).z == pytest.approx(robot.kinematics.fk(robot.origin).z - 20.0)
