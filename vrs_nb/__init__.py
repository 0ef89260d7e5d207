"""vrs_nb: a Virtual Robot Simulator for Jupyter (Mitsubishi RV-M1 off-line programming)."""

from .exceptions import FileFormatError, JointLimitError, Unreachable, VRSError
from .pose import Pose
from .robot import RVM1

__all__ = ["RVM1", "Pose", "Unreachable", "JointLimitError", "FileFormatError", "VRSError"]
__version__ = "0.1.0"
