"""The session: what the panels' buttons do, scripted as a notebook would."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vrs_nb import Pose
from vrs_nb.resources import workcell_dir
from vrs_nb.session import Session


@pytest.fixture
def appendix(robot):
    return Session.open(workcell_dir("appendix"), robot)


def put_tool(session: Session, pose: Pose) -> None:
    assert session.jogger.go_to(session.robot.ik(pose, near=session.jogger.q)[0]).moved
    session._sync()


def test_opening_a_folder_loads_objects_and_program(appendix):
    assert appendix.workcell.names == [f"block{i}" for i in range(1, 7)]
    assert len(appendix.tasks) == 14  # the folder's points.pts


def test_jog_into_a_block_stops_at_the_last_free_pose(appendix):
    appendix.clear_program()
    put_tool(appendix, Pose(350, 0, 80, -90, 0))  # over block2 (top at z = 40), fingers closed
    result = appendix.translate("z", -1.0, steps=60)
    assert result.steps_done < 60 and "block2" in result.reason
    # the fingertips (at the tool point) stop within a step of the block's top face
    assert 40.0 - 1.0 <= appendix.pose.z <= 41.0 + 0.3
    assert "block2" in appendix.message
    appendix.intersection_detection = False
    assert appendix.translate("z", -1.0, steps=5).steps_done == 5


def test_gripping_by_contact_carries_the_object(appendix):
    put_tool(appendix, Pose(350, 100, 80, -90, 74.055))  # over block3, fingers across its 20 mm side
    appendix.open_gripper()
    assert appendix.translate("z", -1.0, steps=52).steps_done == 52  # down to z = 28, around the block
    appendix.close_gripper()
    assert appendix.held == "block3"
    assert appendix.gripper == pytest.approx(19.9, abs=0.06)
    appendix.translate("z", 1.0, steps=50)
    assert appendix.current_object("block3").position[2] == pytest.approx(20.0 + 50.0, abs=1e-6)
    assert "holding block3" in appendix.info_line()
    appendix.open_gripper()
    assert appendix.held is None
    assert appendix.workcell["block3"].position[2] == pytest.approx(70.0, abs=1e-6)
    appendix.reset_objects()
    assert appendix.workcell["block3"].position == (350.0, 100.0, 20.0)


def test_start_end_records_points_and_compute_plays_them(robot):
    session = Session.open(workcell_dir("blocks"), robot)
    session.clear_program()
    session.go_home()
    session.record_point()
    session.turn("waist", 1.0, steps=30)
    session.record_point()
    run = session.compute()
    assert run is not None and len(run.points) == 2
    assert session.message == "no collisions"
    session.set_frame(10**6)
    q, gripper, objects = session.frame_state()
    assert np.allclose(q, robot.home + np.radians([30, 0, 0, 0, 0]))
    assert set(objects) == set(session.workcell.names)


def test_task_buttons_build_the_program_and_errors_land_in_the_message(robot):
    session = Session.open(workcell_dir("blocks"), robot)
    session.clear_program()
    session.put_at("block2", 300, 0, 0)
    session.home()
    with pytest.raises(ValueError):
        session.put_at("ghost", 0, 0, 0)
    assert [str(t) for t in session.tasks] == ["PUT block2 AT 300 0 0 0", "HOME"]
    assert session.compute() is not None
    block2 = session.run.simulation.final_workcell["block2"]
    assert math.dist(block2.position, (300, 0, 20)) < 0.5
    session.put_at("block1", 0, 560, 0)
    assert session.compute() is None and "beyond reach" in session.message
    assert "task 3: PUT block1 AT 0 560 0 0" in session.message


def test_workcell_read_replaces_the_layout_and_a_bad_file_changes_nothing(robot, tmp_path):
    session = Session.open(workcell_dir("blocks"), robot)
    revision = session.revision
    session.read_workcell(workcell_dir("appendix"))
    assert session.workcell["block3"].position == (350.0, 100.0, 20.0) and session.revision > revision
    put_tool(session, Pose(350, 0, 80, -90, 0))  # the jog's intersection check sees the new blocks
    assert "block2" in session.translate("z", -1.0, steps=60).reason
    (tmp_path / "workcell.obj").write_text("WORKCELL OBJECT FILE workcell.obj\n\nPOSITION\n\n#\tNAME\tX\tY\tZ\n"
                                           "1\tblock1\t350.000\tnot-a-number\t20.000\n")
    with pytest.raises(ValueError, match="workcell.obj:6"):
        session.read_workcell(tmp_path)
    assert session.workcell["block3"].position == (350.0, 100.0, 20.0)


def test_display_settings_and_a_held_object_cannot_be_moved_by_hand(appendix):
    appendix.set_background((0.2, 0.4, 0.6))
    appendix.set_ambient(0.7)
    assert appendix.workcell.background == (0.2, 0.4, 0.6) and appendix.workcell.ambient == 0.7
    appendix.open_gripper()
    put_tool(appendix, Pose(350, 100, 28, -90, 74.055))
    appendix.close_gripper()
    assert appendix.held == "block3"
    with pytest.raises(ValueError, match="in the gripper"):
        appendix.move_object("block3", (0, 300, 20))
