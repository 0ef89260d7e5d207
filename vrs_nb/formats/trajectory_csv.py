"""A planned trajectory as CSV, one row per frame, for spreadsheets and plots.

Columns: ``t`` [s], the five joints ``waist .. roll`` [rad], ``gripper`` [mm]
(the fixed start of the header, as ``vrs plan --csv`` promises), then the tool
pose ``x, y, z`` [mm], ``pitch_deg, roll_deg`` [deg] and ``target`` (the
1-based number of the control point the frame is heading to, as in
points.pts).
"""

from __future__ import annotations

import io

import numpy as np

from ..kinematics import JOINTS
from ..fileio import write_text_atomic

HEADER = ("t", *JOINTS, "gripper", "x", "y", "z", "pitch_deg", "roll_deg", "target")
_FORMAT = ["%.6f"] + ["%.9f"] * 5 + ["%.4f"] * 6 + ["%d"]


def write_trajectory_csv(path, trajectory) -> None:
    """Write ``trajectory`` (a ``vrs_nb.planner.Trajectory``) to ``path`` atomically."""
    table = np.column_stack([trajectory.t, trajectory.q, trajectory.gripper, trajectory.pose,
                             trajectory.target + 1])
    buffer = io.StringIO()
    np.savetxt(buffer, table, fmt=_FORMAT, delimiter=",", header=",".join(HEADER), comments="")
    write_text_atomic(path, buffer.getvalue())
