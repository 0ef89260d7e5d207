"""A virtual RV-M1 controller: runs Movemaster commands the way the drive unit does.

It keeps what the real controller keeps (the position table 1..629, the
current joints, the hand, speed and acceleration, tool length, error state),
times every move from the speed level, and records the joint trajectory it
executed, so that a program can be proved here (a dry run) before it reaches
the robot, and compared with the VRS simulation. The pseudo-terminal server
(``pty``) puts it behind a tty for the serial link's tests and ``vrs emulate``.

Behaviour the public drivers leave open, fixed here (see ``docs/RVM1.md``):
- ``MO``/``MP``/``MC``/``IP``/``DP``/``NT``/``OG`` interpolate in joint space
  (all joints start and stop together); ``MS`` and ``DW`` follow a straight
  line through intermediate points (``DW`` uses one every ``DW_STEP_MM``).
- The IK branch chosen is the one nearest the current joints.
- ``MO n, O|C`` opens/closes the hand after the arm arrives.
- ``NT`` goes to the VRS origin (all joints 0), ``OG`` to the VRS home pose.
- A bad command or an unreachable / undefined position puts the controller
  in error mode II (``ER`` answers 2); until ``RS`` it only answers ``ER``,
  ``WH`` and ``PR`` and ignores every other command (no motion).
- Replies end in CR LF; poses print as ``+350.0,+100.0,+121.0,-90.0,+74.1``.
- At power-on: the arm at the origin (as after ``NT``), the hand closed,
  ``SP 4, H`` (``POWER_ON_SPEED``), ``TL`` the URDF's tool length.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

import numpy as np

from ..exceptions import CommandError, ControllerError, JointLimitError, Unreachable
from ..planner import TIME_TO_FULL_SPEED, speed_scale
from ..pose import Pose
from ..units import deg_to_rad, m_to_mm
from .commands import Command, parse_command
from .frames import ControllerFrame, controller_kinematics, tool_length_mm

# Timing model: the planner's (``vrs_nb.planner``), so that a dry run and the
# simulation agree. Speed level n moves each joint at most at
# ``speed_scale(n)`` of its URDF speed limit; acceleration H is the planner's
# ACC 1.00 (full speed in TIME_TO_FULL_SPEED), L half of it
# (assumed; the drive unit's figures are not public). Every move is a
# trapezoidal speed profile, all joints starting and stopping together.
ACCELERATION = {"H": 1.0, "L": 0.5}  # fraction of the full acceleration for SP n, H / SP n, L
POWER_ON_SPEED = 4  # speed level before the first SP (assumed)
DW_STEP_MM = 10.0  # [mm] spacing of the intermediate points of a DW move
SAMPLE_RATE = 30.0  # [1/s] the recorded trajectory's rate, the thesis's movie rate

ERROR_NONE, ERROR_HARDWARE, ERROR_COMMAND = 0, 1, 2
ANSWERED_IN_ERROR = frozenset({"ER", "RS", "WH", "PR"})
TERMINATOR = "\r\n"  # ends every reply line
_REPLY_NUMBER = re.compile(r"[+-]?\d+(\.\d+)?")


@dataclass(frozen=True)
class Step:
    """One executed command and the state it left.

    Attributes:
        index: 0-based count of executed commands; line: source line or None;
        command: the command; reply: its answer (None for non-queries);
        start, end: time [s] the command began and finished;
        q: arm joints after it [rad]; pose: tool pose after it, controller frame
        [mm, deg] (for ``PD``: the pose it defined); gripper: opening [mm].
    """

    index: int
    line: int | None
    command: Command
    reply: str | None
    start: float
    end: float
    q: np.ndarray
    pose: Pose
    gripper: float

    @property
    def duration(self) -> float:
        return self.end - self.start


@dataclass(frozen=True)
class ExecutedTrajectory:
    """What the arm did: samples at ``SAMPLE_RATE`` plus every move's end.

    Attributes:
        t: (N,) time [s]; q: (N, 5) arm joints [rad]; gripper: (N,) opening [mm];
        step: (N,) index of the ``Step`` being executed (-1: the start).
    """

    t: np.ndarray
    q: np.ndarray
    gripper: np.ndarray
    step: np.ndarray


class _Refused(Exception):
    """A command the controller will not carry out (error mode II)."""


class VirtualController:
    """The RV-M1 drive unit in software.

    Args:
        robot: the arm (``vrs_nb.RVM1()`` if None); its URDF limits, joint
            speeds and finger speed are the controller's.
        frame: the controller frame in the workcell (identity by default).
        tool_length: ``TL`` at power-on [mm]; None: the URDF's tool length.
        start: arm joints at power-on [rad]; None: the VRS origin (nested).
        sample_rate: rate of the recorded trajectory [1/s].
    """

    def __init__(self, robot=None, *, frame: ControllerFrame = ControllerFrame(),
                 tool_length: float | None = None, start=None, sample_rate: float = SAMPLE_RATE):
        if robot is None:
            from ..robot import RVM1
            robot = RVM1()
        self.robot = robot
        self.frame = frame
        self.sample_rate = float(sample_rate)
        self.tool_length = tool_length_mm(robot) if tool_length is None else float(tool_length)
        self._kinematics = controller_kinematics(robot, self.tool_length)
        self.q = np.array(robot.origin if start is None else start, dtype=float)
        robot.check_limits(self.q)
        self.gripper = float(robot.gripper_range[0])
        self.positions: dict[int, Pose] = {}
        self.speed = POWER_ON_SPEED
        self.acceleration = "H"
        self.grip_force: tuple[int, int, int] | None = None
        self.position_number: int | None = None  # last position moved to by number (IP/DP)
        self.error_code = ERROR_NONE
        self.error_detail: str | None = None
        self.time = 0.0
        self.received: list[str] = []  # every line that came in, as it came
        self.refused: list[Command] = []  # commands ignored in error mode
        self.steps: list[Step] = []
        finger = robot.model.getJointId("finger_left")
        # [mm/s] both fingers move: the opening changes at twice one finger's speed
        self._finger_rate = 2.0 * float(m_to_mm(robot.model.velocityLimit[robot.model.idx_vs[finger]]))
        self._samples_t = [0.0]
        self._samples_q = [self.q.copy()]
        self._samples_g = [self.gripper]
        self._samples_step = [-1]

    # ------------------------------------------------------------ interface
    def receive(self, text: str) -> str | None:
        """Handle one line as it arrives on the serial port; return the reply (no terminator)."""
        self.received.append(text)
        try:
            cmd = parse_command(text)
        except CommandError as exc:
            if not self.error_code:
                self.enter_error_mode(ERROR_COMMAND, str(exc))
            return None
        return self.execute(cmd)

    def execute(self, cmd: Command) -> str | None:
        """Carry out a checked command; return its reply line (no terminator) or None.

        Never raises for what the real controller would only signal: a refused
        command puts it in error mode (see ``error_code``).
        """
        if self.error_code and cmd.name not in ANSWERED_IN_ERROR:
            self.refused.append(cmd)
            return None
        start = self.time
        index = len(self.steps)
        try:
            reply, pose = getattr(self, f"_do_{cmd.name.lower()}")(cmd, index)
        except _Refused as exc:
            self.enter_error_mode(ERROR_COMMAND, str(exc))
            return None
        self.steps.append(Step(index, cmd.line, cmd, reply, start, self.time, self.q.copy(),
                               pose if pose is not None else self.where(), self.gripper))
        return reply

    def run(self, commands) -> list[Step]:
        """Execute a program; return the steps it took.

        Raises:
            ControllerError: at the first command that leaves the controller in
                error mode, naming its line, the code and the reason.
        """
        first = len(self.steps)
        for cmd in commands:
            self.execute(cmd)
            if self.error_code:
                raise ControllerError(self.error_code, cmd.line, str(cmd), self.error_detail)
        return self.steps[first:]

    def enter_error_mode(self, code: int, detail: str) -> None:
        """Stop accepting commands until ``RS`` (1: hardware, 2: command or position)."""
        self.error_code = code
        self.error_detail = detail

    def where(self) -> Pose:
        """Current tool pose in the controller frame [mm, deg]."""
        return self.frame.to_controller(self._kinematics.fk(self.q))

    def trajectory(self) -> ExecutedTrajectory:
        """The joint trajectory executed so far."""
        return ExecutedTrajectory(np.array(self._samples_t), np.array(self._samples_q),
                                  np.array(self._samples_g), np.array(self._samples_step, dtype=int))

    # ------------------------------------------------------------ commands
    def _do_pd(self, cmd, index):
        n, *values = cmd.args
        self.positions[n] = Pose(*values)
        return None, self.positions[n]

    def _do_he(self, cmd, index):
        pose = Pose(*(round(v, 1) + 0.0 for v in self.where()))
        self.positions[cmd.args[0]] = pose
        return None, pose

    def _do_pc(self, cmd, index):
        first = cmd.args[0]
        last = cmd.arg("last", first)
        for n in range(min(first, last), max(first, last) + 1):
            self.positions.pop(n, None)
        return None, None

    def _do_mo(self, cmd, index):
        n = cmd.args[0]
        self._travel([self._solve(self._stored(n), self.q)], index)
        self.position_number = n
        self._hand(cmd.arg("hand"), index)
        return None, None

    def _do_mp(self, cmd, index):
        self._travel([self._solve(Pose(*cmd.args), self.q)], index)
        return None, None

    def _do_ms(self, cmd, index):
        n, points = cmd.args[0], cmd.args[1]
        self._travel(self._line_to(self._stored(n), points), index)
        self.position_number = n
        self._hand(cmd.arg("hand"), index)
        return None, None

    def _do_dw(self, cmd, index):
        here = self.where()
        dx, dy, dz = cmd.args
        target = Pose(here.x + dx, here.y + dy, here.z + dz, here.pitch, here.roll)
        steps = min(99, max(1, math.ceil(math.dist((0, 0, 0), (dx, dy, dz)) / DW_STEP_MM)))
        self._travel(self._line_to(target, steps), index)
        return None, None

    def _do_mj(self, cmd, index):
        target = self.q + deg_to_rad(np.array(cmd.args, dtype=float))
        try:
            self.robot.check_limits(target)
        except JointLimitError as exc:
            raise _Refused(str(exc)) from None
        self._travel([target], index)
        return None, None

    def _do_mc(self, cmd, index):
        first, last = cmd.args
        numbers = range(first, last + (1 if last >= first else -1), 1 if last >= first else -1)
        path, near = [], self.q
        for n in numbers:
            near = self._solve(self._stored(n), near)
            path.append(near)
        self._travel(path, index)
        self.position_number = last
        return None, None

    def _do_ip(self, cmd, index):
        return self._step_position(index, +1)

    def _do_dp(self, cmd, index):
        return self._step_position(index, -1)

    def _do_nt(self, cmd, index):
        self._travel([np.array(self.robot.origin, dtype=float)], index)
        return None, None

    def _do_og(self, cmd, index):
        self._travel([np.array(self.robot.home, dtype=float)], index)
        return None, None

    def _do_sp(self, cmd, index):
        self.speed = cmd.args[0]
        self.acceleration = cmd.arg("acceleration", self.acceleration)
        return None, None

    def _do_tl(self, cmd, index):
        self.tool_length = cmd.args[0]
        self._kinematics = controller_kinematics(self.robot, self.tool_length)
        return None, None

    def _do_go(self, cmd, index):
        self._hand("O", index)
        return None, None

    def _do_gc(self, cmd, index):
        self._hand("C", index)
        return None, None

    def _do_gp(self, cmd, index):
        self.grip_force = tuple(cmd.args)
        return None, None

    def _do_ti(self, cmd, index):
        self._hold(cmd.args[0] * 0.1, index)
        return None, None

    def _do_wh(self, cmd, index):
        return format_pose(self.where()), None

    def _do_pr(self, cmd, index):
        return format_pose(self._stored(cmd.args[0])), None

    def _do_er(self, cmd, index):
        return str(self.error_code), None

    def _do_rs(self, cmd, index):
        self.error_code, self.error_detail = ERROR_NONE, None
        return None, None

    # ------------------------------------------------------------- helpers
    def _stored(self, n: int) -> Pose:
        if n not in self.positions:
            raise _Refused(f"position {n} is not defined")
        return self.positions[n]

    def _solve(self, pose: Pose, near) -> np.ndarray:
        try:
            return self._kinematics.ik(self.frame.to_workcell(pose), near=near)[0]
        except Unreachable as exc:
            raise _Refused(str(exc)) from None

    def _line_to(self, target: Pose, points: int) -> list[np.ndarray]:
        """Joint waypoints along the straight line to ``target`` through ``points`` intermediate points."""
        here = self.frame.to_workcell(self.where())
        goal = self.frame.to_workcell(target)
        start = np.array(list(here))
        delta = np.array(list(goal)) - start
        delta[3:] = (delta[3:] + 180.0) % 360.0 - 180.0  # pitch and roll turn the short way
        path, near = [], self.q
        for k in range(1, points + 2):
            pose = Pose(*(start + delta * k / (points + 1)))
            try:
                near = self._kinematics.ik(pose, near=near)[0]
            except Unreachable as exc:
                raise _Refused(f"straight line leaves the reach at point {k} of {points + 1}: {exc}") from None
            path.append(near)
        return path

    def _step_position(self, index: int, direction: int):
        if self.position_number is None:
            raise _Refused("no current position number to step from")
        candidates = [n for n in self.positions if (n - self.position_number) * direction > 0]
        if not candidates:
            raise _Refused(f"no stored position {'after' if direction > 0 else 'before'} {self.position_number}")
        n = min(candidates) if direction > 0 else max(candidates)
        self._travel([self._solve(self.positions[n], self.q)], index)
        self.position_number = n
        return None, None

    def _travel(self, waypoints: list[np.ndarray], index: int) -> None:
        """Move through joint waypoints without stopping, timed from the speed level."""
        nodes = [self.q] + [np.asarray(w, dtype=float) for w in waypoints]
        scale = float(speed_scale(self.speed))
        top_speed = self.robot.velocity_limits * scale
        legs = np.array([np.max(np.abs(b - a) / top_speed) for a, b in zip(nodes, nodes[1:])])
        cruise = float(legs.sum())  # [s] the path at top speed, without ramps
        if cruise <= 0.0:
            return
        # time to top speed: the same for every joint, as speed and acceleration both scale its limit
        ramp = scale * TIME_TO_FULL_SPEED / ACCELERATION[self.acceleration]
        total = cruise + ramp if cruise >= ramp else 2.0 * math.sqrt(cruise * ramp)
        ends = np.cumsum(legs)
        times = np.append(np.arange(1, math.ceil(total * self.sample_rate)) / self.sample_rate, total)
        for t in times:
            u = _progress(min(t, total), total, cruise, ramp)
            leg = min(int(np.searchsorted(ends, u)), len(legs) - 1)
            begin = ends[leg] - legs[leg]
            f = (u - begin) / legs[leg] if legs[leg] > 0 else 1.0
            q = nodes[leg] + (nodes[leg + 1] - nodes[leg]) * min(max(f, 0.0), 1.0)
            self._sample(self.time + t, q, self.gripper, index)
        self.q = nodes[-1].copy()
        self.time += total

    def _hand(self, state: str | None, index: int) -> None:
        if state is None:
            return
        lo, hi = self.robot.gripper_range
        target = float(hi if state == "O" else lo)
        duration = abs(target - self.gripper) / self._finger_rate
        if duration <= 0.0:
            return
        start = self.gripper
        times = np.append(np.arange(1, math.ceil(duration * self.sample_rate)) / self.sample_rate, duration)
        for t in times:
            self._sample(self.time + t, self.q, start + (target - start) * t / duration, index)
        self.gripper = target
        self.time += duration

    def _hold(self, duration: float, index: int) -> None:
        if duration > 0.0:
            self.time += duration
            self._sample(self.time, self.q, self.gripper, index)

    def _sample(self, t: float, q, gripper: float, index: int) -> None:
        self._samples_t.append(t)
        self._samples_q.append(np.array(q, dtype=float))
        self._samples_g.append(float(gripper))
        self._samples_step.append(index)


def _progress(t: float, total: float, cruise: float, ramp: float) -> float:
    """Path covered at time ``t`` [s], in seconds of top-speed travel (trapezoidal speed)."""
    accel = 1.0 / ramp
    if cruise >= ramp:  # trapezoid: ramp up, cruise, ramp down
        if t < ramp:
            return 0.5 * accel * t * t
        if t <= total - ramp:
            return 0.5 * ramp + (t - ramp)
    elif t <= total / 2.0:  # triangle: never reaches top speed
        return 0.5 * accel * t * t
    return cruise - 0.5 * accel * (total - t) ** 2


def format_pose(pose: Pose) -> str:
    """A pose in the controller's reply format: ``+350.0,+100.0,+121.0,-90.0,+74.1``."""
    return ",".join(_signed(v) for v in pose)


def _signed(value: float) -> str:
    text = f"{value:+.1f}"
    return "+0.0" if text == "-0.0" else text


def parse_pose_reply(text: str) -> Pose:
    """Read a ``WH``/``PR`` reply (five signed numbers, commas between).

    Raises:
        ValueError: the text is not in that format.
    """
    fields = [f.strip() for f in text.strip().split(",")]
    if len(fields) != 5 or not all(_REPLY_NUMBER.fullmatch(f) for f in fields):
        raise ValueError(f"not a pose reply: {text!r}")
    return Pose(*(float(f) for f in fields))
