"""Unit conversion, in one place.

People read and type millimetres and degrees; Pinocchio and Coal work in
metres and radians. Every conversion between the two goes through here.
The functions take floats or numpy arrays.
"""

from __future__ import annotations

import math

import numpy as np

MM_PER_M = 1000.0


def mm_to_m(length_mm):
    """Length [mm] -> [m]."""
    return length_mm / MM_PER_M


def m_to_mm(length_m):
    """Length [m] -> [mm]."""
    return length_m * MM_PER_M


def deg_to_rad(angle_deg):
    """Angle [deg] -> [rad]."""
    return np.radians(angle_deg) if isinstance(angle_deg, np.ndarray) else math.radians(angle_deg)


def rad_to_deg(angle_rad):
    """Angle [rad] -> [deg]."""
    return np.degrees(angle_rad) if isinstance(angle_rad, np.ndarray) else math.degrees(angle_rad)


def wrap_angle(angle_rad: float) -> float:
    """Angle [rad] wrapped into (-pi, pi]."""
    wrapped = math.remainder(angle_rad, math.tau)
    return math.pi if wrapped == -math.pi else wrapped
