"""Other arms from example-robot-data, beside the RV-M1 (thesis §7: "more types of robots").

A teacher comparing a 5-axis RV-M1 with a 6-axis UR5 or a 7-axis Panda, or an
engineer checking whether a task needs a bigger arm, loads one with
``load_arm("ur5")``: its Pinocchio models, joint limits, forward kinematics of
its tool frame and the numeric IK (``vrs_nb.numeric_ik``), since such arms have
no closed form here. Units at this API, as everywhere: mm and radians.

example-robot-data 6 wheels carry data only: the URDFs and meshes sit under
``site-packages/cmeel.prefix/share/example-robot-data/robots``, and Pinocchio
finds the meshes with ``package_dirs=[<...>/share]``.
"""

from __future__ import annotations

import site
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin

from .exceptions import Unreachable, VRSError
from .numeric_ik import solve_dls
from .units import m_to_mm, mm_to_m

# name -> (URDF inside example-robot-data's robots folder, tool frame)
ARMS = {
    "ur3": ("ur_description/urdf/ur3_robot.urdf", "tool0"),
    "ur5": ("ur_description/urdf/ur5_robot.urdf", "tool0"),
    "ur10": ("ur_description/urdf/ur10_robot.urdf", "tool0"),
    "panda": ("panda_description/urdf/panda.urdf", "panda_hand"),
}


def example_robot_data_share() -> Path:
    """The ``share`` folder holding ``example-robot-data/robots`` (the package's data)."""
    for folder in [*site.getsitepackages(), site.getusersitepackages(), *sys.path]:
        share = Path(folder) / "cmeel.prefix" / "share"
        if (share / "example-robot-data" / "robots").is_dir():
            return share
    raise VRSError("example-robot-data's robots are not installed (pip install example-robot-data)")


@dataclass
class URDFArm:
    """An arm loaded from a URDF, with its tool frame.

    Attributes:
        name: e.g. ``"ur5"``; model, collision_model, visual_model: Pinocchio models (SI);
        tool_frame_id: the frame ``fk``/``ik`` place.
    """

    name: str
    model: pin.Model
    collision_model: pin.GeometryModel
    visual_model: pin.GeometryModel
    tool_frame_id: int

    def __post_init__(self) -> None:
        self.data = self.model.createData()

    @property
    def limits(self) -> tuple[np.ndarray, np.ndarray]:
        """``(lower, upper)`` joint limits [rad, or m for prismatic joints]."""
        return self.model.lowerPositionLimit.copy(), self.model.upperPositionLimit.copy()

    def fk(self, q) -> np.ndarray:
        """4x4 transform of the tool frame at configuration ``q``, translation [mm]."""
        pin.framesForwardKinematics(self.model, self.data, np.asarray(q, dtype=float))
        out = self.data.oMf[self.tool_frame_id].homogeneous.copy()
        out[:3, 3] = m_to_mm(out[:3, 3])
        return out

    def ik(self, target, near=None, *, restarts: int = 8, max_iterations: int = 300) -> np.ndarray:
        """A configuration inside the limits putting the tool frame at ``target`` (4x4, mm).

        Damped least squares from ``near`` (default: mid-range), then random restarts.

        Raises:
            Unreachable: no restart converged; says how far the best attempt stayed.
        """
        target = np.asarray(target, dtype=float)
        goal = pin.SE3(target[:3, :3], mm_to_m(target[:3, 3]))
        lower, upper = self.limits
        start = (lower + upper) / 2 if near is None else np.asarray(near, dtype=float)
        result = solve_dls(self.model, self.data, self.tool_frame_id, goal, start, restarts=restarts,
                           max_iterations=max_iterations)
        if not result.success:
            raise Unreachable(f"{self.name}: no configuration found within the limits; the closest "
                              f"attempt stayed {m_to_mm(result.error):.1f} off (6D error, mm and mrad)",
                              reason="reach", distance_mm=float(m_to_mm(result.error)))
        return result.q


def load_arm(name: str) -> URDFArm:
    """One of ``ARMS`` from example-robot-data."""
    if name not in ARMS:
        raise VRSError(f"unknown arm {name!r} (known: {', '.join(ARMS)})")
    urdf, tool = ARMS[name]
    share = example_robot_data_share()
    path = share / "example-robot-data" / "robots" / urdf
    model, collision, visual = pin.buildModelsFromUrdf(str(path), package_dirs=[str(share)])
    return URDFArm(name, model, collision, visual, model.getFrameId(tool))
