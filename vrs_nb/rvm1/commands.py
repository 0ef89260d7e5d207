"""The Movemaster command language of the RV-M1 controller: parse, check, encode.

A command is a two-letter name and comma-separated arguments, e.g.
``PD 1, 0.0, 589.0, 300.0, 0.0, 0.0`` or ``MO 3, O``. Every command that
reaches the virtual controller or the serial link is a ``Command`` built by
``command()`` or ``parse_command()``, which check the argument count, types
and ranges, so a bad program is rejected before a byte is sent. Lengths are
in mm and angles in degrees, held at the controller's resolution of 0.1.

The table ``SPECS`` is the one place the command set is written down; it
follows the commands public drivers use (see ``docs/RVM1.md``), not the
Mitsubishi manual, and the ranges not quoted there are marked as assumed.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field

from ..exceptions import CommandError

MAX_POSITION = 629  # the controller stores positions 1..629
RESOLUTION = 0.1  # [mm] and [deg]: what the controller holds and prints

_NAME = re.compile(r"^([A-Za-z]{2})(?:\s+|$|(?=[+\-\d.]))(.*)$")
_INT = re.compile(r"^[+-]?\d+$")
_FLOAT = re.compile(r"^[+-]?(\d+\.?\d*|\.\d+)$")


@dataclass(frozen=True)
class Arg:
    """One argument of a command.

    ``kind`` is ``"position"`` (a stored position number 1..629), ``"int"``,
    ``"float"`` (mm or deg, 0.1 resolution), ``"hand"`` (``O`` open / ``C``
    closed) or ``"accel"`` (``H`` high / ``L`` low acceleration).
    """

    name: str
    kind: str
    lower: float | None = None
    upper: float | None = None
    unit: str = ""
    optional: bool = False


@dataclass(frozen=True)
class Spec:
    """What a command takes and does; ``group`` is ``"arm"`` (moves the arm),
    ``"hand"`` (moves the fingers), ``"query"`` (answers a line) or ``"state"``."""

    name: str
    args: tuple[Arg, ...]
    group: str
    summary: str


def _pos(name: str = "position", optional: bool = False) -> Arg:
    return Arg(name, "position", 1, MAX_POSITION, optional=optional)


def _mm(name: str) -> Arg:
    return Arg(name, "float", unit="mm")


def _deg(name: str) -> Arg:
    return Arg(name, "float", unit="deg")


_POSE = (_mm("x"), _mm("y"), _mm("z"), _deg("pitch"), _deg("roll"))

SPECS: dict[str, Spec] = {s.name: s for s in (
    Spec("NT", (), "arm", "nest: return to the mechanical origin"),
    Spec("OG", (), "arm", "origin: move to the reference position"),
    Spec("PD", (_pos(),) + _POSE, "state", "define position n as x, y, z [mm], pitch, roll [deg]"),
    Spec("HE", (_pos(),), "state", "here: store the current pose as position n"),
    Spec("MO", (_pos(), Arg("hand", "hand", optional=True)), "arm",
         "move to position n, joint interpolated; then open (O) or close (C) the hand"),
    Spec("MP", _POSE, "arm", "move to the pose x, y, z, pitch, roll, joint interpolated"),
    Spec("MS", (_pos(), Arg("points", "int", 1, 99), Arg("hand", "hand", optional=True)), "arm",
         "move to position n in a straight line through k intermediate points"),
    Spec("MJ", (_deg("waist"), _deg("shoulder"), _deg("elbow"), _deg("pitch"), _deg("roll")), "arm",
         "turn each joint by the given increment [deg]"),
    Spec("DW", (_mm("x"), _mm("y"), _mm("z")), "arm", "draw: move the tool point by x, y, z [mm]"),
    Spec("MC", (_pos("first"), _pos("last")), "arm", "move continuously through positions first..last"),
    Spec("IP", (), "arm", "move to the next stored position"),
    Spec("DP", (), "arm", "move to the previous stored position"),
    Spec("SP", (Arg("speed", "int", 0, 9), Arg("acceleration", "accel", optional=True)), "state",
         "speed level 0 (slowest) .. 9, acceleration H (high) or L (low)"),
    # 0..300 mm: the range quoted for the Movemaster EX (assumed, not from the manual)
    Spec("TL", (Arg("length", "float", 0.0, 300.0, unit="mm"),), "state",
         "tool length: hand flange to tool point [mm]"),
    Spec("GO", (), "hand", "open the hand"),
    Spec("GC", (), "hand", "close the hand"),
    Spec("GP", (Arg("start_force", "int", 0, 15), Arg("hold_force", "int", 0, 15),
                Arg("start_time", "int", 0, 99)), "state",
         "grip force: starting force 0-15, holding force 0-15, starting time 0-99 [0.1 s]"),
    # 0..32767: a signed 16-bit count of 0.1 s (assumed, not from the manual)
    Spec("TI", (Arg("time", "int", 0, 32767),), "state", "wait time x 0.1 s"),
    Spec("PC", (_pos("first"), _pos("last", optional=True)), "state", "clear position first (..last)"),
    Spec("WH", (), "query", "where: reply the current pose x, y, z, pitch, roll"),
    Spec("PR", (_pos(),), "query", "reply the stored position n"),
    Spec("ER", (), "query", "reply the error state: 0 none, 1 error mode I, 2 error mode II"),
    Spec("RS", (), "state", "reset the error mode"),
)}


@dataclass(frozen=True)
class Command:
    """A checked Movemaster command.

    Attributes:
        name: two-letter name (upper case).
        args: argument values in the order of ``SPECS[name].args`` (ints,
            floats rounded to 0.1, or the letters O/C/H/L); optional ones left
            out are absent.
        line: where it came from in a file (1-based), if it did; not part of equality.
    """

    name: str
    args: tuple = ()
    line: int | None = field(default=None, compare=False)

    @property
    def spec(self) -> Spec:
        return SPECS[self.name]

    @property
    def moves_arm(self) -> bool:
        return self.spec.group == "arm"

    @property
    def moves(self) -> bool:
        """True if the command sets the arm or the hand in motion."""
        return self.spec.group in ("arm", "hand")

    @property
    def replies(self) -> bool:
        """True if the controller answers it with a line."""
        return self.spec.group == "query"

    def arg(self, name: str, default=None):
        """The value of the argument called ``name`` (``default`` if left out)."""
        for a, v in zip(self.spec.args, self.args):
            if a.name == name:
                return v
        return default

    def __str__(self) -> str:
        return encode(self)


def command(name: str, *args, line: int | None = None) -> Command:
    """Build a checked command, e.g. ``command("MO", 3, "O")``.

    Raises:
        CommandError: unknown name, too few or too many arguments, a value
            of the wrong type or out of range (names the argument).
    """
    text = " ".join([name, ", ".join(str(a) for a in args)]).strip()
    spec = _spec(name, text)
    _check_count(spec, len(args), text)
    values = tuple(_value(spec, a, v, text) for a, v in zip(spec.args, args))
    return Command(spec.name, values, line)


def parse_command(text: str, line: int | None = None) -> Command:
    """Parse one command line such as ``"MO 3, O"`` (spaces optional, any case).

    Raises:
        CommandError: as ``command()``, or for text that is not a command.
    """
    stripped = text.strip()
    match = _NAME.match(stripped)
    if not match:
        raise CommandError(stripped, "not a Movemaster command (two letters, then arguments)")
    spec = _spec(match.group(1), stripped)
    rest = match.group(2).strip()
    fields = [f.strip() for f in rest.split(",")] if rest else []
    _check_count(spec, len(fields), stripped)
    values = []
    for a, f in zip(spec.args, fields):
        if not f:
            raise CommandError(stripped, "empty argument", spec.name, a.name)
        values.append(_value(spec, a, _from_text(spec, a, f, stripped), stripped))
    return Command(spec.name, tuple(values), line)


def encode(cmd: Command) -> str:
    """The command as the controller reads it: ``"PD 1, 0.0, 589.0, 300.0, 0.0, 0.0"``."""
    if not cmd.args:
        return cmd.name
    return f"{cmd.name} " + ", ".join(_format(a, v) for a, v in zip(cmd.spec.args, cmd.args))


def format_decimal(value: float) -> str:
    """A length or angle with one decimal and no ``-0.0``, as in a ``PD`` line."""
    text = f"{value:.1f}"
    return "0.0" if text == "-0.0" else text


# ------------------------------------------------------------------ helpers
def _spec(name: str, text: str) -> Spec:
    spec = SPECS.get(name.upper())
    if spec is None:
        raise CommandError(text, f"unknown command {name.upper()!r}", name.upper())
    return spec


def _check_count(spec: Spec, given: int, text: str) -> None:
    most = len(spec.args)
    least = sum(1 for a in spec.args if not a.optional)
    if given < least:
        missing = spec.args[given].name
        raise CommandError(text, f"{spec.name} takes {_count(least, most)}, got {given}", spec.name, missing)
    if given > most:
        raise CommandError(text, f"{spec.name} takes {_count(least, most)}, got {given}", spec.name)


def _count(least: int, most: int) -> str:
    if most == 0:
        return "no arguments"
    n = f"{least}" if least == most else f"{least} to {most}"
    return f"{n} argument{'s' if most != 1 else ''}"


def _from_text(spec: Spec, arg: Arg, text: str, whole: str):
    if arg.kind in ("position", "int"):
        if not _INT.match(text):
            raise CommandError(whole, f"{text!r} is not a whole number", spec.name, arg.name)
        return int(text)
    if arg.kind == "float":
        if not _FLOAT.match(text):
            raise CommandError(whole, f"{text!r} is not a number", spec.name, arg.name)
        return float(text)
    return text.upper()


def _value(spec: Spec, arg: Arg, value, text: str):
    if arg.kind in ("position", "int"):
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not float(value).is_integer():
            raise CommandError(text, f"{value!r} is not a whole number", spec.name, arg.name)
        value = int(value)
        if not arg.lower <= value <= arg.upper:
            what = "position number" if arg.kind == "position" else "value"
            raise CommandError(text, f"{what} {value} is outside {arg.lower}..{arg.upper}", spec.name, arg.name)
        return value
    if arg.kind == "float":
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            raise CommandError(text, f"{value!r} is not a finite number", spec.name, arg.name)
        value = round(float(value), 1) + 0.0  # the controller's 0.1 resolution; + 0.0 drops -0.0
        if arg.lower is not None and not arg.lower <= value <= arg.upper:
            raise CommandError(text, f"{value} {arg.unit} is outside {arg.lower}..{arg.upper} {arg.unit}",
                               spec.name, arg.name)
        return value
    letters = "OC" if arg.kind == "hand" else "HL"
    if not isinstance(value, str) or value.upper() not in letters:
        raise CommandError(text, f"{value!r} must be {' or '.join(letters)}", spec.name, arg.name)
    return value.upper()


def _format(arg: Arg, value) -> str:
    return format_decimal(value) if arg.kind == "float" else str(value)
