"""vrs_nb: a Virtual Robot Simulator for Jupyter (Mitsubishi RV-M1 off-line programming).

The core names a script needs are importable from here; the session, the 3D
view and the panels live in ``vrs_nb.session``, ``vrs_nb.viewer`` and
``vrs_nb.ui`` (imported on demand: the core needs no widget library).
"""

from .controlpoints import ControlPoint, ControlPointList
from .exceptions import FileFormatError, JointLimitError, TaskError, Unreachable, VRSError
from .jog import Jogger
from .planner import Trajectory, plan
from .pose import Pose
from .robot import RVM1
from .task import TaskList
from .workcell import Workcell, WorkcellObject

__all__ = ["RVM1", "Pose", "ControlPoint", "ControlPointList", "Jogger", "plan", "Trajectory", "TaskList",
           "Workcell", "WorkcellObject", "Unreachable", "JointLimitError", "FileFormatError", "TaskError",
           "VRSError"]
__version__ = "0.1.0"
