"""The command line as a user meets it: angles, usage, options, progress, interrupts."""

from __future__ import annotations

import argparse
import json
import math
import os
import signal
import subprocess
import sys
import textwrap
import threading
from pathlib import Path

import pytest

from somersault.cli import build_parser, main, parse_angle, parse_number

PAPER = ["--momentum", "70", "--u-max", "4", "--x0", "-0.5", "0", "-1.5707963267948966",
         "--target", "0", "0", "7.853981633974483"]
WRITTEN = ["--momentum", "70", "--u-max", "4", "--x0", "-0.5", "0", "-pi/2",
           "--target", "0", "0", "2.5pi"]


@pytest.mark.parametrize("text, value", [
    ("0", 0.0), ("-0.5", -0.5), ("+1.5e-3", 1.5e-3), (".5", 0.5), ("pi", math.pi),
    ("-pi/2", -math.pi / 2), ("2.5pi", 2.5 * math.pi), ("3*pi/4", 0.75 * math.pi),
    ("-90deg", -math.pi / 2), ("450deg", 2.5 * math.pi), ("1e2/4", 25.0), ("π", math.pi),
    ("2 pi", 2 * math.pi), ("-inf", -math.inf),
])
def test_angles_as_a_user_writes_them(text, value):
    assert parse_angle(text) == pytest.approx(value, rel=1e-15)


@pytest.mark.parametrize("text", ["", "pi deg", "1/0", "pi/", "2pipi", "٧٠", "1_000", "0x10",
                                  "__import__('os')", "1e", "--", "deg"])
def test_anything_else_is_not_an_angle(text):
    with pytest.raises(argparse.ArgumentTypeError, match="not an angle"):
        parse_angle(text)


@pytest.mark.parametrize("text", ["٧٠", "1_000", " 70", "70 ", "seventy", "0x10", "1e", ""])
def test_numbers_are_ascii_numbers(text):
    with pytest.raises(argparse.ArgumentTypeError, match="not a number"):
        parse_number(text)
    assert parse_number("-1.5e3") == -1500.0 and math.isinf(parse_number("inf"))


def test_written_angles_plan_what_their_values_do(capsys):
    assert main(["plan", *WRITTEN, "--json"]) == 0
    written = json.loads(capsys.readouterr().out)
    assert main(["plan", *PAPER, "--json"]) == 0
    numeric = json.loads(capsys.readouterr().out)
    assert written["T"] == pytest.approx(numeric["T"], rel=1e-15)
    assert written["target"] == pytest.approx(numeric["target"], rel=1e-15)
    degrees = ["--x0", "-0.5", "0", "-90deg", "--target", "0", "0", "450deg"]
    assert main(["plan", *PAPER[:4], *degrees, "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["T"] == pytest.approx(numeric["T"], rel=1e-15)


def test_somersault_alone_lists_the_commands(capsys):
    assert main([]) == 2
    captured = capsys.readouterr()
    out = captured.out
    assert captured.err == "somersault: error: a command is required\n"
    assert out.startswith("usage: somersault")
    for command in ("plan", "verify", "dive", "reproduce", "plot", "animate"):
        assert f"\n    {command}" in out


def test_version(capsys):
    from somersault import __version__

    assert main(["--version"]) == 0
    assert capsys.readouterr().out == f"somersault {__version__}\n"


@pytest.mark.parametrize("argv, message", [
    (["plan", "--mom", "70", "--u-max", "4"],
     "unrecognized arguments: --mom 70 (did you mean --momentum?)"),
    (["plan", "--momentum", "70"], "the following arguments are required: --u-max, --x0, "
                                   "--target"),
    (["plan", *PAPER, "--final-tim", "3"], "unrecognized arguments: --final-tim 3 (did you mean "
                                          "--final-time?)"),
    (["dive", "--u-max", "4", "--drop", "10", "--takeoff-velocity", "6"],
     "the following arguments are required: --momentum"),
    (["dive", "--u-max", "4", "--drop", "10", "--takeoff-velocity", "6", "--solve-for",
      "momentum", "--method", "min-effort"], "--method cannot be combined with --solve-for"),
    (["plan", *PAPER[:4], "--x0", "0", "0", "--target", "0", "0", "1"],
     "argument --x0: expected 3 values (PSI1 PSI2 THETA), got 2"),
    (["plan", *PAPER[:2], "--u-max", "٤"], "argument --u-max: not a number: '٤'"),
    (["verify", *PAPER, "--gravity"], "argument --gravity: expected one argument"),
    (["--quiet", "plan", *PAPER], "--quiet goes after the command: somersault plan --quiet"),
    (["plan", *PAPER[:4], "--x0", "0", "0", "0", "--target", "0", "0", "*pi"],
     "argument --target: not an angle: '*pi'"),
    (["reproduce", "--dpi", "9" * 5000], "argument --dpi: not an integer: '99999"),
    (["plan", *PAPER, "--method", "x" * 300], "invalid choice: 'xxxxx"),
])
def test_usage_errors_say_what_is_wrong_in_one_line(capsys, argv, message):
    assert main(argv) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    assert captured.err.count("\n") == 1 and message in captured.err
    assert len(captured.err) < 300  # what the user typed is quoted by its start


def test_arguments_must_be_text(capsys):
    assert main(["plan", 1, 2]) == 2
    assert "arguments must be text" in capsys.readouterr().err


@pytest.mark.parametrize("argv, shown", [(["plan", "--help"], b"kg\\xb7m\\xb2/s"),
                                         (["plan", *PAPER], b"final error, simulated")])
def test_an_ascii_terminal_gets_escapes_not_a_traceback(argv, shown):
    environment = {**os.environ, "PYTHONIOENCODING": "ascii:strict"}
    process = _run(*argv, env=environment)
    stdout, stderr = process.communicate(timeout=60)
    assert process.returncode == 0 and stderr == b""
    assert shown in stdout


def test_every_option_has_help_and_shared_options_agree():
    parser = build_parser()
    for name, command in parser.commands.items():
        for action in command._actions:
            assert action.help, f"{name} {action.option_strings} has no help text"
    dive_help = parser.commands["dive"].format_help()
    assert "bang-bang, min-effort" in dive_help
    verify, dive = parser.commands["verify"].arity, parser.commands["dive"].arity
    for option in ("--gravity", "--takeoff-velocity", "--horizontal-velocity", "--momentum",
                   "--u-max", "--body", "--json", "--quiet"):
        assert verify[option] == dive[option], option


def test_a_final_time_says_which_speed_it_used(capsys):
    assert main(["plan", *PAPER, "--final-time", "2.1"]) == 0
    out = capsys.readouterr().out
    assert "(lowered from u_max = 4 to meet the final time)" in out
    speed = next(line for line in out.splitlines() if line.startswith("joint speed"))
    assert 0 < float(speed.split()[3]) < 4


def test_verify_ends_in_pass_or_fail(capsys):
    assert main(["verify", *PAPER, "--quiet"]) == 0
    last = capsys.readouterr().out.splitlines()[-1]
    assert last.startswith("PASS: mujoco follows eq. (2)")
    # A step too coarse for a stiff servo: the run diverges.
    assert main(["verify", *PAPER, "--timestep", "0.01", "--stiffness", "3000", "--quiet"]) == 1
    out = capsys.readouterr().out
    assert out.count("\n") == 1 and out.startswith("FAIL: the MuJoCo run failed")
    assert main(["verify", *PAPER, "--timestep", "0.01", "--stiffness", "3000", "--json"]) == 1
    assert json.loads(capsys.readouterr().out)["passed"] is False


UNCERTIFIED_BODY = """M = 59.846405550421096
m1 = 8.21939221850392
m2 = 8.510844566512436
l1 = 0.6138504155981076
l2 = 0.6314127284782403
r = 0.16516705258453726
J = 2.0133968335764223
J1 = 0.19905815636384358
J2 = 0.0
"""


def test_a_time_optimal_answer_that_pontryagin_does_not_certify_says_so(tmp_path, capsys):
    """A motion that rests tucked for a third of its flight (bench_time_optimal_peer.py, 2.7 turns).

    The law's refinement of its rest does not converge, and on the
    piecewise constant rates of the structured refinement the switch and
    singular-arc residuals are about 3e-4 (tolerance 1e-5): it lands,
    uncertified.
    """
    body = tmp_path / "body.toml"
    body.write_text(UNCERTIFIED_BODY)
    argv = ["plan", "--body", str(body), "--momentum", "26.381140156262184",
            "--u-max", "2.9537350253306687",
            "--x0", "-0.7121865118058228", "0.3350578183704629", "3.1036870681007285",
            "--target", "-0.8681794085459418", "-0.8252832592793868", "19.976377186727213",
            "--method", "time-optimal", "--json", "--quiet"]
    assert main(argv) == 0
    captured = capsys.readouterr()
    data = json.loads(captured.out)
    assert data["optimality_certified"] is False and data["pontryagin"]["holds"] is False
    assert data["singular_arcs"] == "piecewise"
    failures = data["pontryagin"]["failures"]
    assert set(failures) == {"switch_residual", "singular_residual"}
    assert max(map(abs, data["final_error"])) <= 1e-7
    assert captured.err.startswith("somersault: warning: the time-optimal motion lands, but")
    for name, value in failures.items():
        assert f"{name.replace('_', ' ')} {value:.1e}" in captured.err
    assert captured.err.count("\n") == 1
    assert main(["plan", *PAPER, "--method", "time-optimal", "--json", "--quiet"]) == 0
    captured = capsys.readouterr()
    assert json.loads(captured.out)["optimality_certified"] is True and captured.err == ""


def test_long_work_shows_its_phases_on_stderr_and_json_stays_one_object(capsys):
    assert main(["plan", *PAPER, "--method", "time-optimal", "--json"]) == 0
    captured = capsys.readouterr()
    json.loads(captured.out)  # one object, nothing else
    lines = captured.err.splitlines()
    assert len(lines) >= 2 and all(line.startswith("somersault: time-optimal: ") for line in lines)
    assert any("basin search" in line for line in lines)


def test_least_momentum_needs_no_momentum_to_start_from(capsys):
    argv = ["dive", "--u-max", "4", "--drop", "10", "--takeoff-velocity", "4",
            "--somersaults", "0", "--solve-for", "momentum", "--json"]
    assert main(argv) == 0
    captured = capsys.readouterr()
    assert json.loads(captured.out)["momentum"] == 0.0
    assert "least momentum, trial 1" in captured.err


def _run(*argv, **options):
    return subprocess.Popen([sys.executable, "-m", "somersault", *argv], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, **options)


def _interrupted_at(process, progress: bytes) -> None:
    """Ctrl-C once ``progress`` appears on stderr: one line, status 130, no traceback."""
    for line in process.stderr:
        if progress in line:
            break
    process.send_signal(signal.SIGINT)
    _, stderr = process.communicate(timeout=60)
    assert process.returncode == 130
    assert stderr.decode().splitlines()[-1] == "somersault: interrupted"
    assert b"Traceback" not in stderr


def test_ctrl_c_is_one_line_status_130_and_leaves_no_partial_file(tmp_path):
    out = tmp_path / "out"
    _interrupted_at(_run("reproduce", "--out", str(out), "--dpi", "50"), b"writing")
    assert not (out / "report.md").exists()
    for path in out.iterdir():  # what was written is whole: no temporary file is left
        assert "partial" not in path.name and path.stat().st_size > 0


def test_a_file_name_stdout_cannot_encode_is_printed_escaped(tmp_path):
    folder = os.fsencode(tmp_path) + b"/figures\xff"
    environment = {**os.environ, "PYTHONIOENCODING": "utf-8:strict"}
    process = _run("animate", *PAPER, "--no-mp4", "--quiet", "--out", folder, env=environment)
    stdout, stderr = process.communicate(timeout=120)
    assert process.returncode == 0, stderr
    assert "figures\\udcff" in stdout.decode() and stderr == b""
    assert (Path(os.fsdecode(folder)) / "animation.gif").stat().st_size > 0


def test_ctrl_c_stops_an_optimiser_too():
    """IPOPT would catch the signal itself and a callback's KeyboardInterrupt would become a
    failed run: the interrupt is passed on when the solve returns (or ends the process). The
    request's optimisation runs for seconds after its basin search begins (the paper's target
    takes under a second then, and a fast machine could finish before the signal arrived)."""
    request = [*PAPER[:-1], "6.5pi", "--method", "time-optimal"]
    _interrupted_at(_run("plan", *request), b"basin search")


def test_a_ctrl_c_a_library_swallowed_still_ends_the_command_with_status_130():
    """CasADi's argument conversion swallows a KeyboardInterrupt raised inside it (a Ctrl-C
    landing there would be lost and the command would finish with status 0): the command that
    received SIGINT reports it all the same."""
    code = textwrap.dedent("""
        import os, signal, sys
        from somersault.cli import commands, main
        # Ctrl-C as in a terminal: a test run started as a background job inherits
        # SIGINT ignored, and Python then installs no handler of its own.
        signal.signal(signal.SIGINT, signal.default_int_handler)
        make_plan = commands._make_plan
        def swallowing(args):
            try:
                os.kill(os.getpid(), signal.SIGINT)  # a real Ctrl-C, its handler runs here
                for _ in range(10**6):
                    pass
            except KeyboardInterrupt:
                pass  # as CasADi's conversion of an argument does
            else:
                raise SystemExit("the signal's handler did not run")
            return make_plan(args)
        commands._make_plan = swallowing
        sys.exit(main(sys.argv[1:]))
        """)
    result = subprocess.run([sys.executable, "-c", code, "plan", *PAPER], capture_output=True,
                            text=True, timeout=120, check=False)
    assert result.returncode == 130, result.stderr
    assert result.stderr.splitlines()[-1] == "somersault: interrupted"
    assert "Traceback" not in result.stderr


def test_the_interrupt_watch_reads_no_byte_of_a_pipe_opened_after_it_stops(monkeypatch):
    """The watching thread, about to read as the command ends, takes no byte of a later pipe.

    Its read end, closed under it, would free the number for the next pipe
    (a subprocess's stdout in the same process) and the thread would read the
    first byte off that.
    """
    from somersault.cli import interrupts

    reading, resume, threads = threading.Event(), threading.Event(), []

    class Os:  # the module's os, its read held until the command has ended
        def __getattr__(self, name):
            return getattr(os, name)

        @staticmethod
        def read(fd, count):
            threads.append(threading.current_thread())
            reading.set()
            resume.wait(10)
            return os.read(fd, count)

    monkeypatch.setattr(interrupts, "os", Os())
    watch = interrupts.watch_interrupts()
    assert reading.wait(10)
    watch.stop()
    later, writer = os.pipe()
    try:
        os.write(writer, b"{}")
        os.close(writer)
        resume.set()
        threads[0].join(10)
        assert not threads[0].is_alive()
        assert os.read(later, 16) == b"{}"
    finally:
        os.close(later)
