"""Where example-robot-data keeps its robots (the SO-101, the Panda and the UR5 come from it).

example-robot-data 6 wheels carry data only: the URDFs and meshes sit under
``site-packages/cmeel.prefix/share/example-robot-data/robots``, and Pinocchio
finds the meshes with ``package_dirs=[<...>/share]``.
"""

from __future__ import annotations

import site
import sys
from pathlib import Path

from ..exceptions import VRSError


def example_robot_data_share() -> Path:
    """The ``share`` folder holding ``example-robot-data/robots`` (the package's data)."""
    for folder in [*site.getsitepackages(), site.getusersitepackages(), *sys.path]:
        share = Path(folder) / "cmeel.prefix" / "share"
        if (share / "example-robot-data" / "robots").is_dir():
            return share
    raise VRSError("example-robot-data's robots are not installed (pip install example-robot-data)")


__all__ = ["example_robot_data_share"]
