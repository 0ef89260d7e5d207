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
