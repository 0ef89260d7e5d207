"""Fixtures of the real-browser tests: JupyterLab on 127.0.0.1 and headless Chromium.

The tests skip (saying why) only when Debian's /usr/bin/chromium or Python
playwright is missing; tests/run.sh installs both. Screenshots go to
``test-artifacts/`` at the repository root.
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from harness import CHROMIUM  # noqa: E402

REPO = HERE.parent.parent


def pytest_collection_modifyitems(items):
    reason = None
    if not CHROMIUM.exists():
        reason = f"{CHROMIUM} is missing (Debian package chromium; tests/run.sh installs it)"
    elif importlib.util.find_spec("playwright") is None:
        reason = "Python playwright is missing (pip install -e .[test])"
    for item in items:
        if HERE in Path(item.fspath).parents:
            item.add_marker(pytest.mark.browser)
            if reason:
                item.add_marker(pytest.mark.skip(reason=reason))


@pytest.fixture
def artifacts() -> Path:
    folder = REPO / "test-artifacts"
    folder.mkdir(exist_ok=True)
    return folder
