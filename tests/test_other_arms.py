"""Other arms from example-robot-data: loaded, FK against datasheet numbers, numeric IK round trips."""

from __future__ import annotations

import numpy as np
import pytest

from vrs_nb.exceptions import Unreachable, VRSError
from vrs_nb.other_arms import load_arm


def test_ur5_zero_pose_matches_its_datasheet():
    # UR5 DH parameters [mm]: d1 89.159, a2 425, a3 392.25, d4 109.15, d5 94.65, d6 82.3. At all
    # joints zero the arm lies stretched along X: x = a2 + a3, y = d4 + d6, z = d1 - d5.
    arm = load_arm("ur5")
    assert arm.fk(np.zeros(6))[:3, 3] == pytest.approx([425 + 392.25, 109.15 + 82.3, 89.159 - 94.65], abs=1e-6)


@pytest.mark.parametrize("name", ["ur5", "panda"])
def test_numeric_ik_round_trips_random_configurations(name):
    arm = load_arm(name)
    lower, upper = arm.limits
    rng = np.random.default_rng(7)
    for q in rng.uniform(lower, upper, size=(15, arm.model.nq)):
        target = arm.fk(q)
        solution = arm.ik(target)
        assert np.all(solution >= lower - 1e-9) and np.all(solution <= upper + 1e-9)
        reached = arm.fk(solution)
        assert np.linalg.norm(reached[:3, 3] - target[:3, 3]) < 1e-6  # [mm]
        assert np.abs(reached[:3, :3] - target[:3, :3]).max() < 1e-9


def test_out_of_reach_and_unknown_arms_say_so():
    arm = load_arm("ur5")
    far = np.eye(4)
    far[:3, 3] = (2000.0, 0.0, 0.0)  # the UR5 reaches about 850 mm
    with pytest.raises(Unreachable, match="ur5: no configuration"):
        arm.ik(far, restarts=2)
    with pytest.raises(VRSError, match="unknown arm 'puma'"):
        load_arm("puma")
