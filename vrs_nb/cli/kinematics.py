"""``vrs fk`` and ``vrs ik``: the RV-M1's kinematics from the shell.

Joints are in degrees, as everywhere a person types or reads them; ``--rad``
takes (fk) or prints (ik) radians instead, as points.pts holds them.
"""

from __future__ import annotations

import argparse

from . import number

JOINT_NAMES = ("waist", "shoulder", "elbow", "pitch", "roll")


def register(sub) -> None:
    fk = sub.add_parser("fk", help="tool pose x y z [mm] pitch roll [deg] of joints W S E P R [deg]")
    for name in JOINT_NAMES:
        fk.add_argument(name, type=number, help=f"{name} [deg; rad with --rad]")
    fk.add_argument("--rad", action="store_true", help="the joints are in radians (as in points.pts)")
    fk.set_defaults(func=_fk)
    ik = sub.add_parser("ik", help="every joint solution [deg] for a tool pose X Y Z [mm] PITCH ROLL [deg]")
    for name in ("x", "y", "z", "pitch", "roll"):
        ik.add_argument(name, type=number, help=f"{name} [{'mm' if name in 'xyz' else 'deg'}]")
    ik.add_argument("--rad", action="store_true", help="print the joints in radians (as in points.pts)")
    ik.set_defaults(func=_ik)


def _fk(args: argparse.Namespace) -> int:
    from .. import RVM1
    from ..units import deg_to_rad

    robot = RVM1()
    q = [getattr(args, name) for name in JOINT_NAMES]
    q = q if args.rad else [deg_to_rad(v) for v in q]
    robot.check_limits(q)
    print(robot.fk(q))
    return 0


def _ik(args: argparse.Namespace) -> int:
    from .. import RVM1, Pose
    from ..pose import fixed_number
    from ..units import rad_to_deg

    robot = RVM1()
    for q in robot.ik(Pose(args.x, args.y, args.z, args.pitch, args.roll)):
        print(" ".join(fixed_number(v, 9) if args.rad else fixed_number(rad_to_deg(float(v)), 6) for v in q))
    return 0
