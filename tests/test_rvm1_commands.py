"""The Movemaster command language: every command parses, checks its arguments and encodes back."""

from __future__ import annotations

import pytest

from vrs_nb.exceptions import CommandError
from vrs_nb.rvm1.commands import SPECS, command, encode, parse_command

# one valid line per command of the issue's list, written as a user would type it
VALID = {
    "NT": "NT", "OG": "OG", "PD": "PD 1, 0.0, 589.0, 300.0, 0.0, 0.0", "HE": "HE 12",
    "MO": "MO 3, O", "MP": "MP 350, 100, 121, -90, 74.1", "MS": "MS 5, 10, C",
    "MJ": "MJ 10, -5, 0, 0, 90", "DW": "DW 0, 0, -50", "MC": "MC 1, 14", "IP": "IP", "DP": "DP",
    "SP": "SP 9, H", "TL": "TL 107", "GO": "GO", "GC": "GC", "GP": "GP 10, 5, 30", "TI": "TI 20",
    "PC": "PC 1, 629", "WH": "WH", "PR": "PR 629", "ER": "ER", "RS": "RS",
}


def test_the_issue_command_set_is_covered():
    assert set(VALID) <= set(SPECS)


@pytest.mark.parametrize("name", sorted(VALID))
def test_each_command_parses_and_round_trips(name):
    cmd = parse_command(VALID[name], line=7)
    assert cmd.name == name and cmd.line == 7
    again = parse_command(encode(cmd))
    assert again == cmd and encode(again) == encode(cmd)


def test_encoding_is_the_thesis_layout():
    assert encode(parse_command("pd 1,0,589,300,0,0")) == "PD 1, 0.0, 589.0, 300.0, 0.0, 0.0"
    assert encode(parse_command("sp 9,h")) == "SP 9, H"
    assert encode(parse_command("MO 14,C")) == "MO 14, C"
    assert encode(command("PD", 4, 350.04, 99.96, -0.04, -90, 74.05)) == "PD 4, 350.0, 100.0, 0.0, -90.0, 74.0"


def test_optional_arguments():
    assert parse_command("MO 3").args == (3,)
    assert parse_command("SP 4").arg("acceleration") is None
    assert parse_command("PC 7").arg("last", 7) == 7
    assert parse_command("MS 2, 99").args == (2, 99)


@pytest.mark.parametrize("text, field, words", [
    ("MO 0", "position", "outside 1..629"),
    ("MO 630", "position", "outside 1..629"),
    ("PD 630, 0, 0, 0, 0, 0", "position", "outside 1..629"),
    ("PR 0", "position", "outside 1..629"),
    ("SP 10", "speed", "outside 0..9"),
    ("SP -1", "speed", "outside 0..9"),
    ("SP 5, X", "acceleration", "H or L"),
    ("GP 16, 5, 3", "start_force", "outside 0..15"),
    ("GP 10, 16, 3", "hold_force", "outside 0..15"),
    ("GP 10, 5, 100", "start_time", "outside 0..99"),
    ("MS 2, 0", "points", "outside 1..99"),
    ("MS 2, 100", "points", "outside 1..99"),
    ("TL 300.1", "length", "outside"),
    ("TI -1", "time", "outside"),
    ("MO 3, X", "hand", "O or C"),
    ("MO 1.5", "position", "whole number"),
    ("PD 1, 0, 0, 0, 0, abc", "roll", "not a number"),
    ("PD 1, 2, 3", "z", "takes 6 arguments, got 3"),
    ("MJ 1, 2, 3, 4", "roll", "takes 5 arguments, got 4"),
    ("GP 10, 5", "start_time", "takes 3 arguments, got 2"),
    ("PD 1,, 2, 3, 4, 5", "x", "empty argument"),
])
def test_bad_arguments_name_the_argument(text, field, words):
    with pytest.raises(CommandError) as info:
        parse_command(text)
    assert info.value.field == field
    assert words in str(info.value)


@pytest.mark.parametrize("text, words", [
    ("XY 1", "unknown command 'XY'"),
    ("MOVE 1", "not a Movemaster command"),
    ("", "not a Movemaster command"),
    ("NT 1", "takes no arguments, got 1"),
    ("MO 1, C, 2", "takes 1 to 2 arguments, got 3"),
])
def test_bad_commands(text, words):
    with pytest.raises(CommandError, match=words):
        parse_command(text)


def test_command_builder_checks_like_the_parser():
    with pytest.raises(CommandError):
        command("MO", 630)
    with pytest.raises(CommandError):
        command("PD", 1, float("nan"), 0, 0, 0, 0)
    with pytest.raises(CommandError):
        command("SP", True)
    assert command("MO", 3.0, "o") == parse_command("MO 3, O")


def test_groups():
    assert parse_command("MO 1").moves_arm and parse_command("MS 1, 3").moves_arm
    assert parse_command("GO").moves and not parse_command("GO").moves_arm
    assert parse_command("WH").replies and parse_command("PR 1").replies and parse_command("ER").replies
    assert not parse_command("PD 1, 0, 0, 0, 0, 0").moves
