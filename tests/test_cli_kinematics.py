"""``vrs fk`` / ``vrs ik`` as a user runs them: output, exit codes, no tracebacks."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest


def vrs(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", "from vrs_nb.cli import main; raise SystemExit(main())", *args],
                          capture_output=True, text=True, timeout=60)


def test_fk_takes_degrees_and_radians_with_rad():
    # home: the arm stretched up-forward, hand in line with the forearm (pitch joint 90 deg)
    out = vrs("fk", "0", "0", "0", "90", "0")
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == ["0", "589", "300", "0", "0"]
    out = vrs("fk", "--rad", "0", "0", "0", "1.5707963", "0")  # as points.pts writes it
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == ["0", "589", "300", "0", "0"]


def test_ik_prints_every_solution_in_degrees_or_radians():
    out = vrs("ik", "350", "100", "121", "-90", "74.1", "--rad")
    assert out.returncode == 0, out.stderr
    rows = [[float(v) for v in line.split()] for line in out.stdout.splitlines()]
    assert all(len(r) == 5 for r in rows)
    # the Appendix's point 4 (joints -1.292 0.374 -0.982 0.608 1.292)
    assert np.allclose(rows[0], [-1.292, 0.374, -0.982, 0.608, 1.292], atol=2e-3)
    degrees = [[float(v) for v in line.split()] for line in vrs("ik", "350", "100", "121", "-90", "74.1")
               .stdout.splitlines()]
    assert np.allclose(degrees, np.degrees(rows), atol=1e-5)


@pytest.mark.parametrize("args", [("fk", "0", "0", "0"), ("fk", "0", "0", "0", "x", "0"), ("ik", "1", "2"), (),
                                  ("fk", "0", "0", "0", "nan", "0"), ("ik", "inf", "0", "300", "0", "0")])
def test_bad_usage_is_one_line_and_exit_2(args):
    out = vrs(*args)
    assert out.returncode == 2
    assert "Traceback" not in out.stderr
    assert len(out.stderr.strip().splitlines()) == 1


def test_unreachable_is_exit_1_with_the_reason():
    out = vrs("ik", "0", "800", "300", "0", "0")
    assert out.returncode == 1
    assert "beyond reach by 211.0 mm" in out.stderr
    assert "Traceback" not in out.stderr


def test_console_script_is_installed():
    out = subprocess.run(["vrs", "fk", "0", "0", "0", "0", "0"], capture_output=True, text=True, timeout=60)  # origin
    assert out.returncode == 0
    assert out.stdout.split() == ["0", "410", "121", "-90", "0"]


@pytest.mark.parametrize("name", ["so101", "panda"])
def test_other_arms_take_their_own_joints(name):
    """fk takes one angle per joint of --robot, ik prints as many; ik's first solution is the pose again."""
    from vrs_nb.robots import load_robot

    robot = load_robot(name)
    q_deg = np.degrees(robot.home) + 5.0  # a posture off the home, inside the limits
    out = vrs("fk", "--robot", name, *[f"{v:.6f}" for v in q_deg])
    assert out.returncode == 0, out.stderr
    pose = [float(v) for v in out.stdout.split()]
    assert pose == pytest.approx(list(robot.fk(np.radians(q_deg))), abs=1e-3)  # the library's, to the printed places
    solutions = vrs("ik", "--robot", name, *out.stdout.split())
    assert solutions.returncode == 0, solutions.stderr
    first = [float(v) for v in solutions.stdout.splitlines()[0].split()]
    assert len(first) == len(robot.joint_names)
    assert list(robot.fk(np.radians(first))) == pytest.approx(pose, abs=2e-3)


def test_a_wrong_joint_count_or_robot_is_exit_2_naming_the_joints():
    out = vrs("fk", "--robot", "panda", "0", "0", "0", "0", "0")
    assert out.returncode == 2 and "panda takes 7 joints (panda_joint1" in out.stderr and "got 5" in out.stderr
    out = vrs("ik", "--robot", "kuka", "0", "400", "300", "0", "0")
    assert out.returncode == 2 and "unknown robot 'kuka'" in out.stderr
