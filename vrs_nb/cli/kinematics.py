"""``vrs fk`` and ``vrs ik``: the RV-M1's kinematics from the shell."""

from __future__ import annotations

import argparse

from . import number


def register(sub) -> None:
    fk = sub.add_parser("fk", help="tool pose x y z [mm] pitch roll [deg] of joints W S E P R [rad]")
    for name in ("waist", "shoulder", "elbow", "pitch", "roll"):
        fk.add_argument(name, type=number, help=f"{name} [rad]")
    fk.set_defaults(func=_fk)
    ik = sub.add_parser("ik", help="every joint solution [rad] for a tool pose X Y Z [mm] PITCH ROLL [deg]")
    for name in ("x", "y", "z", "pitch", "roll"):
        ik.add_argument(name, type=number, help=f"{name} [{'mm' if name in 'xyz' else 'deg'}]")
    ik.set_defaults(func=_ik)


def _fk(args: argparse.Namespace) -> int:
    from .. import RVM1

    robot = RVM1()
    q = [args.waist, args.shoulder, args.elbow, args.pitch, args.roll]
    robot.check_limits(q)
    print(robot.fk(q))
    return 0


def _ik(args: argparse.Namespace) -> int:
    from .. import RVM1, Pose

    robot = RVM1()
    for q in robot.ik(Pose(args.x, args.y, args.z, args.pitch, args.roll)):
        print(" ".join(f"{v:.9f}" for v in q))
    return 0
