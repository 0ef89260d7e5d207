"""Shared fixtures: the robot and the thesis Appendix sample files."""

from __future__ import annotations

from pathlib import Path

import pytest

from vrs_nb import RVM1

REPO = Path(__file__).resolve().parent.parent
APPENDIX = REPO / "workcells" / "appendix"


@pytest.fixture(scope="session")
def robot() -> RVM1:
    return RVM1()


@pytest.fixture(scope="session")
def appendix_dir() -> Path:
    return APPENDIX


@pytest.fixture
def app(robot, appendix_dir):
    """The VRS app on the blocks workcell, no front end."""
    from vrs_nb.session import Session
    from vrs_nb.ui import VRS

    return VRS(Session.open(appendix_dir.parent / "blocks", robot))
