"""File formats of the VRS: points.pts, trajectories, workcells, lights, device files, tasks."""

from __future__ import annotations

import math
from pathlib import Path

from ..exceptions import FileFormatError


def number_field(text: str, path: str | Path, line: int, field: str) -> float:
    """The finite number in field ``field`` of line ``line`` of ``path``, or a ``FileFormatError`` naming them."""
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not math.isfinite(value):
        raise FileFormatError(path, line, f"not a number: {text!r}", field=field)
    return value


def fixed_field(value: float, decimals: int) -> str:
    """``value`` with exactly ``decimals`` places, as the thesis's files write numbers (never ``-0.000``)."""
    text = f"{value:.{decimals}f}"
    return text[1:] if text.startswith("-") and float(text) == 0.0 else text
