"""The thesis Appendix samples parsed by hand, independently of vrs_nb's readers.

Tests compare the product against these numbers, so this parsing is
deliberately naive and separate from ``vrs_nb.formats``.
"""

from __future__ import annotations

import re
from pathlib import Path

APPENDIX = Path(__file__).resolve().parent.parent / "workcells" / "appendix"


def points_rows() -> list[list[float]]:
    """Rows of points.pts: POINT, VEL, ACC, WAIST, SHOULDER, ELBOW, PITCH, ROLL, GRIPPER."""
    rows = []
    for line in (APPENDIX / "points.pts").read_text().splitlines():
        fields = line.split("\t")
        if len(fields) == 9 and fields[0].isdigit():
            rows.append([float(f) for f in fields])
    return rows


def pd_lines() -> list[tuple[int, float, float, float, float, float]]:
    """The ``PD n, x, y, z, pitch, roll`` lines of rvm1.bas."""
    out = []
    for line in (APPENDIX / "rvm1.bas").read_text().splitlines():
        m = re.search(r'"PD (\d+), ([-\d.]+), ([-\d.]+), ([-\d.]+), ([-\d.]+), ([-\d.]+)"', line)
        if m:
            out.append((int(m.group(1)), *(float(g) for g in m.groups()[1:])))
    return out
