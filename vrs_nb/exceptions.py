"""Errors a user of vrs_nb can meet, each carrying the offending values.

Every error is a ``VRSError``; the ones about bad values are also
``ValueError`` so that ordinary ``except ValueError`` code catches them.
"""

from __future__ import annotations


class VRSError(Exception):
    """Base class of every vrs_nb error."""


class Unreachable(VRSError, ValueError):
    """No arm configuration reaches a target pose.

    Attributes:
        pose: the target that failed.
        reason: ``"reach"`` (too far or too close) or ``"limit"``.
        distance_mm: for ``"reach"``, how far beyond the reachable shell [mm].
        joint: for ``"limit"``, the joint that would leave its range.
        limit_deg: for ``"limit"``, the limit it would pass [deg].
        excess_deg: for ``"limit"``, by how much [deg].
    """

    def __init__(self, message: str, *, pose=None, reason: str = "reach",
                 distance_mm: float | None = None, joint: str | None = None,
                 limit_deg: float | None = None, excess_deg: float | None = None):
        super().__init__(message)
        self.pose = pose
        self.reason = reason
        self.distance_mm = distance_mm
        self.joint = joint
        self.limit_deg = limit_deg
        self.excess_deg = excess_deg


class JointLimitError(VRSError, ValueError):
    """A joint value lies outside its range.

    Attributes:
        joint: joint name; value_deg, lower_deg, upper_deg: the value and range [deg]
        (for the gripper: value and range in mm).
    """

    def __init__(self, joint: str, value: float, lower: float, upper: float, unit: str = "deg"):
        side = "lower" if value < lower else "upper"
        limit = lower if value < lower else upper
        super().__init__(
            f"{joint} = {value:.3f} {unit} is beyond its {side} limit {limit:.3f} {unit} "
            f"(range {lower:.3f} .. {upper:.3f} {unit})"
        )
        self.joint = joint
        self.value = value
        self.lower = lower
        self.upper = upper
        self.unit = unit


class FileFormatError(VRSError, ValueError):
    """A file could not be read; names the file, the line and the field.

    Attributes:
        path: the file; line: 1-based line number (None: the whole file);
        field: the column or keyword at fault (may be None); detail: what is wrong.
    """

    def __init__(self, path, line: int | None, detail: str, field: str | None = None):
        where = f"{path}" + (f":{line}" if line is not None else "")
        what = f" field {field}:" if field else ""
        super().__init__(f"{where}:{what} {detail}")
        self.path = str(path)
        self.line = line
        self.field = field
        self.detail = detail


class ControlPointError(VRSError, ValueError):
    """A control point setting (speed level VEL, ACC, shape of the joints) is invalid.

    Attributes:
        field: ``"VEL"``, ``"ACC"``, ``"q"`` or ``"gripper"``; value: what was given;
        lower, upper: the allowed range (None where it does not apply).
    """

    def __init__(self, field: str, value, detail: str, lower: float | None = None,
                 upper: float | None = None):
        super().__init__(f"{field} = {value!r}: {detail}")
        self.field = field
        self.value = value
        self.lower = lower
        self.upper = upper
        self.detail = detail


class PathError(VRSError, ValueError):
    """A path cannot be planned as asked (e.g. a straight line leaves the reach).

    Attributes:
        point: 0-based index of the control point the failing motion heads to
            (None: the whole path); reason: what is wrong.
    """

    def __init__(self, reason: str, point: int | None = None):
        where = f"control point {point + 1}: " if point is not None else ""
        super().__init__(where + reason)
        self.point = point
        self.reason = reason
