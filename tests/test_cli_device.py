"""``vrs bas``, ``vrs program``, ``vrs replay``, ``vrs emulate``, ``vrs send`` from the shell's side."""

from __future__ import annotations

import re
import signal
import subprocess
import sys

import pytest

from appendix_data import pd_lines
from vrs_nb.cli import main
from vrs_nb.rvm1.commands import parse_command
from vrs_nb.rvm1.controller import VirtualController
from vrs_nb.rvm1.link import Link, SerialSettings
from vrs_nb.rvm1.pty import PtyServer


def test_bas_prints_the_device_control_file(capsys, appendix_dir):
    assert main(["bas", str(appendix_dir / "points.pts")]) == 0
    out = capsys.readouterr().out
    lines = out.splitlines()
    assert lines[0] == 'OPEN "COM2:9600,E,7,2,CS5000,DS5000" FOR RANDOM AS #2'
    assert len(lines) == 30 and out.endswith('PRINT #2, "MO 14, C"\r\n')
    first_pd = [float(v) for v in re.findall(r"-?\d+\.\d", lines[1])]
    assert first_pd == list(pd_lines()[0][1:])


def test_bas_to_a_file_with_another_port(tmp_path, capsys, appendix_dir):
    out = tmp_path / "rvm1.bas"
    assert main(["bas", str(appendix_dir / "points.pts"), "-o", str(out), "--port", "COM1", "--numbered"]) == 0
    assert out.read_text().splitlines()[0] == '10 OPEN "COM1:9600,E,7,2,CS5000,DS5000" FOR RANDOM AS #2'
    assert f"wrote {out}" in capsys.readouterr().err


def test_program_writes_one_command_a_line(tmp_path, appendix_dir):
    out = tmp_path / "pick.prg"
    assert main(["program", str(appendix_dir / "points.pts"), "-o", str(out)]) == 0
    lines = out.read_text().splitlines()
    assert lines[0].startswith("# ") and lines[1] == "TL 107.0" and lines[2] == "PD 1, 0.0, 589.0, 300.0, 0.0, 0.0"
    assert lines[-1] == "MO 14, C" and len(lines) == 31


def test_replay_prints_every_pd_and_move_and_the_final_wh(capsys, appendix_dir):
    assert main(["replay", str(appendix_dir / "rvm1.bas")]) == 0
    out = capsys.readouterr().out.splitlines()
    moves = [line for line in out if re.match(r"line +\d+ +MO ", line)]
    assert len(moves) == 14 and len([line for line in out if re.match(r"line +\d+ +PD ", line)]) == 14
    assert moves[4].split()[:4] == ["line", "21", "MO", "5,"] and "+350.0,+100.0,+28.0,-90.0,+74.1" in moves[4]
    assert "WH +350.0,-100.0,+200.0,-90.0,+105.9" in out


def test_replay_error_exits_1_with_line_and_code(tmp_path, capsys):
    program = tmp_path / "p.prg"
    program.write_text("NT\nPD 1, 0, 589, 300, 0, 0\nMO 2, O\nMO 1\n")
    assert main(["replay", str(program)]) == 1
    captured = capsys.readouterr()
    assert "vrs: line 3: MO 2, O: controller error 2: position 2 is not defined" in captured.err
    assert "MO 1" not in captured.out  # it stopped there


def test_replay_of_a_malformed_program_exits_2(tmp_path, capsys):
    program = tmp_path / "p.prg"
    program.write_text("NT\nMO 630\n")
    assert main(["replay", str(program)]) == 2
    assert f"{program}:2: field position" in capsys.readouterr().err


def test_send_dry_run(tmp_path, capsys, appendix_dir):
    assert main(["send", str(appendix_dir / "rvm1.bas"), "--dry-run", "--workcell", str(appendix_dir)]) == 0
    assert "rehearsal (limits, dry run, collisions): 29 commands" in capsys.readouterr().out
    bad = tmp_path / "bad.prg"
    bad.write_text("SP 9\nPD 1, 0, 900, 300, 0, 0\nMO 1\n")
    assert main(["send", str(bad), "--dry-run"]) == 1
    out = capsys.readouterr().out
    assert "line 2: PD 1" in out and "beyond reach" in out and "line 3: dry run" in out


def test_send_through_the_emulator(capsys, robot, appendix_dir):
    controller = VirtualController(robot)
    with PtyServer(controller) as server:
        assert main(["send", str(appendix_dir / "rvm1.bas"), "--port", server.device, "--timeout", "0.2"]) == 0
    out = capsys.readouterr().out
    assert f"sent 29 commands to {server.device}" in out
    assert "line   30  MO 14, C" in out and "WH +350.0,-100.0,+200.0,-90.0,+105.9" in out
    assert controller.received.count("WH") == 14


def test_send_refuses_a_failing_program_unless_forced(tmp_path, capsys, robot):
    bad = tmp_path / "bad.prg"
    bad.write_text("PD 1, 0, 589, 300, 0, 0\nPD 2, 0, 900, 300, 0, 0\nMO 1\nMO 2\n")
    controller = VirtualController(robot)
    with PtyServer(controller) as server:
        args = ["send", str(bad), "--port", server.device, "--timeout", "0.2"]
        assert main(args) == 1
        assert "line 2: PD 2" in capsys.readouterr().err and controller.received == []
        assert main(args + ["--force"]) == 1
    assert "vrs: line 4: MO 2: controller error 2" in capsys.readouterr().err
    assert controller.received[-2:] == ["MO 2", "ER"]


def test_send_usage_errors(capsys, appendix_dir):
    assert main(["send", str(appendix_dir / "rvm1.bas")]) == 2
    assert "--port DEVICE is needed" in capsys.readouterr().err
    assert main(["send", str(appendix_dir / "rvm1.bas"), "--port", "/dev/nonexistent-rvm1"]) == 2
    assert "cannot open /dev/nonexistent-rvm1" in capsys.readouterr().err


def test_emulate_serves_until_ctrl_c():
    code = "import sys; from vrs_nb.cli import main; sys.exit(main(['emulate']))"
    proc = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    try:
        device = proc.stdout.readline().strip()
        assert re.fullmatch(r"/dev/pts/\d+", device)
        with Link(device, SerialSettings(timeout=5.0)) as link:
            link.transact(parse_command("OG"))
            assert str(link.where()) == "0 589 300 0 0"
        assert proc.stdout.readline().strip() == "> OG"
    finally:
        proc.send_signal(signal.SIGINT)
        assert proc.wait(timeout=20) == 0


@pytest.mark.parametrize("command", ["bas", "program", "replay", "emulate", "send"])
def test_help_lists_the_command(capsys, command):
    with pytest.raises(SystemExit):
        main([command, "--help"])
    assert "usage: vrs " + command in capsys.readouterr().out
