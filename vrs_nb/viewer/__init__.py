"""The 3D view: meshcat's viewer as a Jupyter widget, the VRS scene, cameras, the movie, HTML export.

Start with ``VRSScene(robot, workcell).view()``; ``Visualizer`` is the
meshcat-python-compatible scene underneath (Pinocchio's ``MeshcatVisualizer``
draws into it unchanged).
"""

from .cameras import GRIPPER_CAMERA, CameraPose, Cameras, looking_along
from .visualizer import Scene, Visualizer
from .widget import MeshcatWidget

__all__ = ["Visualizer", "Scene", "MeshcatWidget", "CameraPose", "Cameras", "GRIPPER_CAMERA", "looking_along"]
