"""Where the bundled robot description and workcells live.

From an installed wheel they sit inside the package (``vrs_nb/data``); from a
checkout or an editable install they are the repository's own ``urdf/`` and
``workcells/`` folders. Both layouts resolve through these functions.
"""

from __future__ import annotations

from pathlib import Path

_PACKAGE = Path(__file__).resolve().parent


def _data_root() -> Path:
    installed = _PACKAGE / "data"
    if (installed / "urdf").is_dir():
        return installed
    return _PACKAGE.parent


def urdf_path(name: str = "rvm1.urdf") -> Path:
    """Path of a bundled URDF file."""
    return _data_root() / "urdf" / name


def workcells_dir() -> Path:
    """Folder holding the bundled workcells (``blocks``, ...)."""
    return _data_root() / "workcells"


def workcell_dir(name: str) -> Path:
    """Folder of one bundled workcell, e.g. ``workcell_dir("blocks")``."""
    return workcells_dir() / name
