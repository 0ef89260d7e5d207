"""mm/m and deg/rad conversions live in vrs_nb/units.py only (the project's units rule).

The scan parses every Python file of the package (words in strings, docstrings
and comments do not count; f-string fields do) and flags a direct conversion:
a name ``radians`` / ``degrees`` / ``deg2rad`` / ``rad2deg`` / ``MM_PER_M``
(``math.radians``, ``np.degrees``, ``from math import radians`` ...), a
``1000`` or ``0.001`` multiplied or divided by something, and a ``180``
multiplied or divided by something naming ``pi``. A 1000 that is no length
ratio (a count, the bound in ``bounded(0.001, 1000, "mm")``) is no factor of a
product and passes; so is a polynomial's ``180 * u ** 2``.
"""

from __future__ import annotations

import ast
import math
from pathlib import Path

import numpy as np
import pytest

import vrs_nb
from vrs_nb.units import deg_to_rad, m_to_mm, mm_to_m, rad_to_deg

PACKAGE = Path(vrs_nb.__file__).parent
# file (relative to vrs_nb/) -> why it may convert directly
EXCLUDED = {
    "units.py": "the one place conversions are written",
}
CONVERTING_NAMES = {"radians", "degrees", "deg2rad", "rad2deg", "MM_PER_M"}
RATIOS = {1000.0, 0.001}  # mm per m, m per mm
HALF_TURN_DEG = 180.0  # a conversion when the other factor names pi (a polynomial's 180 is not)


def direct_conversions(source: str) -> list[tuple[int, str]]:
    """(line, source line) of every direct unit conversion in Python ``source``, in line order."""
    lines = source.splitlines()
    found = set()
    for node in ast.walk(ast.parse(source)):
        if _converts(node):
            found.add((node.lineno, lines[node.lineno - 1].strip()))
    return sorted(found)


def _converts(node: ast.AST) -> bool:
    if isinstance(node, ast.Attribute):
        return node.attr in CONVERTING_NAMES
    if isinstance(node, ast.Name):
        return node.id in CONVERTING_NAMES
    if isinstance(node, ast.alias):  # from math import radians
        return node.name in CONVERTING_NAMES
    if isinstance(node, (ast.BinOp, ast.AugAssign)) and isinstance(node.op, (ast.Mult, ast.Div)):
        pair = (node.left, node.right) if isinstance(node, ast.BinOp) else (node.target, node.value)
        for factor, other in (pair, pair[::-1]):
            value = _number(factor)
            if value in RATIOS or (value == HALF_TURN_DEG and _names_pi(other)):
                return True
    return False


def _number(node: ast.AST) -> float | None:
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.USub, ast.UAdd)):
        node = node.operand
    if isinstance(node, ast.Constant) and type(node.value) in (int, float):
        return float(node.value)
    return None


def _names_pi(node: ast.AST) -> bool:
    return any(isinstance(n, ast.Attribute) and n.attr in ("pi", "tau") or isinstance(n, ast.Name)
               and n.id in ("pi", "tau") for n in ast.walk(node))


def test_the_scan_finds_each_kind_of_direct_conversion_and_ignores_text():
    source = '''
import math, numpy as np
from math import radians  # flagged
a = math.radians(30)  # flagged
b = np.degrees(a)  # flagged
c = np.deg2rad([1.0, 2.0])  # flagged
d = length / 1000.0  # flagged
e = 1e3 * length  # flagged
f = angle * math.pi / 180  # flagged
f = 180.0 / np.pi * f  # flagged
g = x * 0.001  # flagged
g *= 1000  # flagged
h = y / MM_PER_M  # flagged
"""math.radians(1) / 1000 in a docstring"""
limit = 1000  # a count; math.degrees in a comment
bound = range(0, 1000)
message = f"off by {math.degrees(diff):.3g} deg"  # flagged
step = 180 + angle
jerk = 60 * u - 180 * u ** 2
'''
    flagged = [n for n, line in enumerate(source.splitlines(), 1) if line.endswith("# flagged")]
    assert len(flagged) == 12
    assert [line for line, _ in direct_conversions(source)] == flagged


def test_no_direct_unit_conversion_outside_units_py():
    offences = []
    for path in sorted(PACKAGE.rglob("*.py")):
        name = path.relative_to(PACKAGE).as_posix()
        if name in EXCLUDED:
            continue
        offences += [f"vrs_nb/{name}:{line}: {text}" for line, text in direct_conversions(path.read_text("utf-8"))]
    assert not offences, "convert through vrs_nb/units.py instead:\n" + "\n".join(offences)


@pytest.mark.parametrize("deg, rad", [(180.0, math.pi), (90.0, math.pi / 2), (-45.0, -math.pi / 4), (0.0, 0.0)])
def test_angles_both_ways_scalar(deg, rad):
    assert deg_to_rad(deg) == pytest.approx(rad, abs=1e-15)
    assert rad_to_deg(rad) == pytest.approx(deg, abs=1e-12)
    assert type(deg_to_rad(deg)) is float and type(rad_to_deg(rad)) is float


def test_angles_and_lengths_of_arrays_and_sequences():
    for given in ([0.0, 90.0, -180.0], (0.0, 90.0, -180.0), np.array([0.0, 90.0, -180.0])):
        got = deg_to_rad(given)
        assert isinstance(got, np.ndarray)
        np.testing.assert_allclose(got, [0.0, math.pi / 2, -math.pi], atol=1e-15)
        np.testing.assert_allclose(rad_to_deg(got), [0.0, 90.0, -180.0], atol=1e-12)
    np.testing.assert_array_equal(mm_to_m([300.0, 250.0, 160.0]), [0.3, 0.25, 0.16])
    np.testing.assert_array_equal(m_to_mm(np.array([0.179, 1.0])), [179.0, 1000.0])
    assert mm_to_m(12.0) == 0.012 and m_to_mm(0.3) == 300.0
