"""The VRS app on the SO-101 in JupyterLab, in headless Chromium (issue 12): the workcell's
robot.txt picks the arm, the path panel's joint buttons are the SO-101's, there is no teaching box
(it is the RV-M1's controller), and turning the pan joint turns the arm in the view.
Screenshots: test-artifacts/so101_before.png and so101_after.png, for a person to look at."""

from __future__ import annotations

import shutil
from io import BytesIO
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from harness import CHROMIUM, chromium_page, jupyter_lab, notebook, wait_for

REPO = Path(__file__).resolve().parents[2]

pytestmark = [pytest.mark.browser,
              pytest.mark.skipif(not CHROMIUM.exists(), reason="needs Debian's chromium at /usr/bin/chromium")]


def test_app_on_the_so101(tmp_path, artifacts):
    root = tmp_path / "lab"
    root.mkdir()
    shutil.copytree(REPO / "workcells" / "so101_blocks", root / "so101_blocks")
    (root / "so101.ipynb").write_text(notebook("from vrs_nb.ui import VRS\napp = VRS.open('so101_blocks')\napp"))
    with jupyter_lab(root) as lab, chromium_page(lab, width=1400, height=1000) as lab_page:
        page = lab_page.page
        lab_page.open("so101.ipynb")
        lab_page.run_cell(0, timeout=240)
        canvas = page.locator(".vrs-view canvas").first
        canvas.wait_for(timeout=120_000)
        assert lab_page.execute("print(app.session.robot.name)").strip() == "so101"
        for joint in ("shoulder_pan", "shoulder_lift", "elbow_flex", "wrist_flex", "wrist_roll"):
            page.locator("button", has_text=joint).first.wait_for(timeout=30_000)
        assert page.locator(".lm-TabBar-tabLabel", has_text="pendant").count() == 0
        lab_page.wait_until_view_has_the_scene()  # the arm as it stands, however slowly it arrives
        before = canvas.screenshot()
        page.screenshot(path=str(artifacts / "so101_before.png"))
        start = float(lab_page.execute("print(app.session.q[0])"))
        lab_page.execute("app.path_panel.steps.value = 25")  # one click turns the pan joint 25 deg
        page.locator('button[title="rotate +1\u00b0"]').first.click()
        wait_for(lab_page, f"abs(app.session.q[0] - {start} - __import__('math').radians(25)) < 1e-9")
        lab_page.wait_until_view_has_the_scene()  # the turned arm, however slowly it arrives
        after = canvas.screenshot()
        page.screenshot(path=str(artifacts / "so101_after.png"))
        errors = [e for e in lab_page.console_errors if "favicon" not in e]
        assert not errors, errors
    a = np.asarray(Image.open(BytesIO(before)).convert("L"), dtype=int)
    b = np.asarray(Image.open(BytesIO(after)).convert("L"), dtype=int)
    changed = np.mean(np.abs(a - b) > 30)
    assert changed > 0.002, f"only {changed:.2%} of the view changed"  # the arm turned in the picture
