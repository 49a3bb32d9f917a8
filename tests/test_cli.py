"""The command line: output formats, and one line on stderr with status 2 for every bad input."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from somersault.cli import EXIT_FAILED, EXIT_UNREACHABLE, main
from somersault.paper import EXAMPLE

from .conftest import REPRODUCTION

PAPER = ["--body", "nam2003", "--momentum", "70", "--u-max", "4",
         "--x0", "-0.5", "0", "-1.5707963267948966", "--target", "0", "0", "7.853981633974483"]
GOOD_BODY = ("M = 40.0\nm1 = 10.0\nm2 = 15.0\nl1 = 0.6\nl2 = 0.9\nr = 0.15\nJ = 1.054\n"
             "J1 = 0.0\nJ2 = 0.0\n")


#: The paper's printed switching times (s), and half a unit of their last digit.
PRINTED = dict(EXAMPLE.printed)
HALF_DIGIT = 0.5 * 10.0 ** -EXAMPLE.printed_digits


def agrees_with_the_paper(T):
    return abs(T - PRINTED["T"]) <= HALF_DIGIT


def run(capsys, *args):
    status = main(list(args))
    captured = capsys.readouterr()
    return status, captured.out, captured.err


def test_plan_json_has_the_documented_keys(capsys, paper_plan):
    status, out, err = run(capsys, "plan", *PAPER, "--json")
    assert status == 0 and err == ""
    data = json.loads(out)
    for key in ("sequence", "t1", "t2", "T", "eta1", "eta2", "q3_t1", "alternatives",
                "final_error"):
        assert key in data
    assert data["sequence"] == "-+"
    assert agrees_with_the_paper(data["T"])
    assert data["T"] == pytest.approx(paper_plan.T, rel=1e-15)
    assert data["alternatives"][0]["sequence"] == "+-"
    assert set(data["alternatives"][0]) >= {"sequence", "T"}
    assert len(data["final_error"]) == 3
    assert max(abs(e) for e in data["final_error"]) <= 1e-9


def test_plan_table_is_readable(capsys, paper_plan):
    status, out, _ = run(capsys, "plan", *PAPER)
    assert status == 0
    assert "t1 [s]" in out and f"{paper_plan.t1:.6f}" in out and f"{paper_plan.T:.6f}" in out
    assert "alternative +-" in out and "final error, simulated [rad]" in out


def test_plan_proves_a_lower_bound_on_the_request(capsys, paper_plan):
    from somersault import lower_bound

    status, out, err = run(capsys, "plan", *PAPER, "--lower-bound", "--json")
    assert status == 0 and err == ""
    data = json.loads(out)["lower_bound"]
    assert set(data) >= {"T", "upper", "gap", "multiplier", "spacing", "cells"}
    bound = lower_bound(paper_plan)
    assert data["T"] == pytest.approx(bound.T, rel=1e-9) and data["T"] < paper_plan.T
    status, out, _ = run(capsys, "plan", *PAPER, "--lower-bound")
    assert status == 0
    assert f"lower bound on T [s]          {bound.T:.6f}" in out
    assert f"{100 * bound.gap:.2f} % of T" in out
    # Without the flag nothing is proved.
    assert "lower_bound" not in json.loads(run(capsys, "plan", *PAPER, "--json")[1])
    # At a final time the plan lowers its speed; the bound is still for the u_max asked for,
    # below the two-switch plan's T at full speed (the time-optimal method's is lower still).
    status, out, _ = run(capsys, "plan", *PAPER, "--final-time", "2.9", "--lower-bound",
                         "--json")
    data = json.loads(out)
    assert status == 0 and data["lower_bound"]["u_max"] == 4.0
    assert data["lower_bound"]["T"] == pytest.approx(lower_bound(paper_plan).T, rel=1e-2)
    assert data["lower_bound"]["T"] < paper_plan.T


def test_a_toml_body(capsys, tmp_path, paper_plan):
    path = tmp_path / "diver.toml"
    path.write_text(GOOD_BODY)  # the preset's numbers: the same plan
    status, out, _ = run(capsys, "plan", *PAPER, "--body", str(path), "--json")
    assert status == 0 and json.loads(out)["t2"] == pytest.approx(paper_plan.t2, rel=1e-15)
    assert abs(json.loads(out)["t2"] - PRINTED["t2"]) <= HALF_DIGIT


def test_modulo_2pi_flag(capsys):
    args = ["plan", *PAPER[:7], "0", "0", "0", "--target", "0", "0", "-3.14159", "--json"]
    status, _, err = run(capsys, *args)
    assert status == EXIT_UNREACHABLE and "--modulo-2pi" in err
    status, out, _ = run(capsys, *args, "--modulo-2pi")
    assert status == 0 and json.loads(out)["turns"] == 1


@REPRODUCTION
def test_reproduce_prints_the_table(reproduction):
    assert reproduction.status == 0
    out = reproduction.out
    assert f"{PRINTED['t2']:.4f}" in out and "DISAGREES" not in out
    assert reproduction.report.is_file()
    # The table, a blank line, then every file written, by name: nothing else is printed.
    lines = out.splitlines()
    files = [path.name for path in reproduction.files]
    assert lines[0].startswith("Nam & So (2003), section 5: paper vs computed")
    assert lines[8] == "" and lines[9] == f"wrote {len(files)} files to {reproduction.folder}:"
    assert sorted(line.strip() for line in lines[10:]) == files and len(lines) == 10 + len(files)


def test_negative_numbers_in_exponent_form_are_values_not_options(capsys):
    # argparse alone would read "-1e1" as an unknown option and "-5e-1" likewise.
    args = replace_option(PAPER, "--x0", "-5e-1", "0", "-1.5707963267948966")
    status, out, err = run(capsys, "plan", *args, "--json")
    assert status == 0 and err == ""
    assert agrees_with_the_paper(json.loads(out)["T"])
    # The mirror image of the paper's dive: momentum -70, every angle negated.
    mirror = replace_option(replace_option(replace_option(PAPER, "--momentum", "-7e1"),
                                           "--x0", "5e-1", "0", "1.5707963267948966"),
                            "--target", "0", "0", "-7.853981633974483")
    status, out, err = run(capsys, "plan", *mirror, "--json")
    assert status == 0 and err == ""
    assert agrees_with_the_paper(json.loads(out)["T"]) and json.loads(out)["sequence"] == "+-"
    status, _, err = run(capsys, "plan", *replace_option(PAPER, "--u-max", "-inf"))
    assert status == 2 and err.count("\n") == 1 and err.startswith("somersault: error: ")
    assert "u_max" in err and "-inf" in err


def replace_option(args, option, *values):
    args = list(args)
    i = args.index(option)
    count = {"--x0": 3, "--target": 3}.get(option, 1)
    return args[:i + 1] + list(values) + args[i + 1 + count:]


def body_file(tmp_path, text):
    path = tmp_path / "body.toml"
    path.write_text(text)
    return str(path)


def with_body(tmp_path, text):
    return replace_option(PAPER, "--body", body_file(tmp_path, text))


BAD = {
    "mass <= 0": lambda tmp: with_body(tmp, GOOD_BODY.replace("M = 40.0", "M = -40.0")),
    "length not finite": lambda tmp: with_body(tmp, GOOD_BODY.replace("l1 = 0.6", "l1 = inf")),
    "negative inertia": lambda tmp: with_body(tmp, GOOD_BODY.replace("J1 = 0.0", "J1 = -0.1")),
    "u_max <= 0": lambda tmp: replace_option(PAPER, "--u-max", "0"),
    "u_max not a number": lambda tmp: replace_option(PAPER, "--u-max", "fast"),
    "NaN state": lambda tmp: replace_option(PAPER, "--x0", "nan", "0", "0"),
    "infinite target": lambda tmp: replace_option(PAPER, "--target", "0", "0", "inf"),
    "short vector": lambda tmp: PAPER[:7] + ["0", "0"] + PAPER[10:],
    "missing file": lambda tmp: replace_option(PAPER, "--body", str(tmp / "absent.toml")),
    "malformed file": lambda tmp: with_body(tmp, "M = = 1"),
    "unknown key": lambda tmp: with_body(tmp, GOOD_BODY + "head = 1.0\n"),
    "missing key": lambda tmp: with_body(tmp, GOOD_BODY.replace("J2 = 0.0\n", "")),
    "unknown preset": lambda tmp: replace_option(PAPER, "--body", "acrobat"),
    "zero momentum": lambda tmp: replace_option(PAPER, "--momentum", "0"),
    "unreachable target": lambda tmp: replace_option(PAPER, "--target", "0", "0", "-3"),
    "time-optimal, u_max too large": lambda tmp: replace_option(PAPER, "--u-max", "1e4")
    + ["--method", "time-optimal"],
    "time-optimal, target too far": lambda tmp: replace_option(PAPER, "--target", "130", "0",
                                                               "7.85")
    + ["--method", "time-optimal"],
    # A basin search runs before the refusal: --quiet keeps its progress lines off stderr.
    "time-optimal, unreachable target": lambda tmp: replace_option(PAPER, "--target", "0", "0",
                                                                   "-3")
    + ["--method", "time-optimal", "--quiet"],
    "time-optimal, target behind the drift": lambda tmp: replace_option(
        replace_option(PAPER, "--u-max", "2"), "--target", "-0.5", "0", "-3")
    + ["--method", "time-optimal"],
}
#: What each message names: the field or option, and the value where it is the user's own.
EXPECTED = {
    "mass <= 0": ("M", "-40"), "length not finite": ("l1", "inf"),
    "negative inertia": ("J1", "-0.1"), "u_max <= 0": ("u_max",),
    "u_max not a number": ("--u-max", "fast"), "NaN state": ("x0[0]", "nan"),
    "infinite target": ("target[2]", "inf"), "short vector": ("--x0",),
    "missing file": ("body",), "malformed file": ("body",),  # the path, cut if long
    "unknown key": ("head",), "missing key": ("J2",), "unknown preset": ("acrobat",),
    "time-optimal, u_max too large": ("u_max", "10000"),
    "time-optimal, target too far": ("target", "130"),
}
#: Requests that are well formed but refused: what the message names (the hint that helps).
REFUSED = {
    "zero momentum": ("momentum", "time-optimal"),
    "unreachable target": ("-3", "--modulo-2pi"),
    "time-optimal, unreachable target": ("u_max",),
    "time-optimal, target behind the drift": ("target",),
}
#: Their exit statuses: out of reach (proved), or the optimiser found no motion.
REFUSED_STATUS = {
    "zero momentum": EXIT_UNREACHABLE, "unreachable target": EXIT_UNREACHABLE,
    "time-optimal, unreachable target": EXIT_FAILED,
    "time-optimal, target behind the drift": EXIT_UNREACHABLE,
}
assert set(EXPECTED) | set(REFUSED) == set(BAD) and not set(EXPECTED) & set(REFUSED)


@pytest.mark.parametrize("case", sorted(EXPECTED))
def test_bad_input_is_one_line_on_stderr_with_status_2(capsys, tmp_path, case):
    status, out, err = run(capsys, "plan", *BAD[case](tmp_path))
    assert status == 2
    assert out == ""
    assert err.count("\n") == 1 and err.startswith("somersault: error: ")
    assert all(word in err for word in EXPECTED[case]), err
    assert "Traceback" not in err


@pytest.mark.parametrize("case", sorted(REFUSED))
def test_a_refused_request_is_one_line_on_stderr_with_an_error_status(capsys, tmp_path, case):
    status, out, err = run(capsys, "plan", *BAD[case](tmp_path))
    assert status == REFUSED_STATUS[case]
    assert out == ""
    assert err.count("\n") == 1 and err.startswith("somersault: error: ")
    assert all(word in err for word in REFUSED[case]), err
    assert "Traceback" not in err


def test_python_dash_m_and_the_console_script(tmp_path):
    ok = subprocess.run([sys.executable, "-m", "somersault", "plan", *PAPER, "--json"],
                        capture_output=True, text=True, check=False)
    assert ok.returncode == 0 and json.loads(ok.stdout)["sequence"] == "-+"
    script = Path(sys.executable).with_name("somersault")
    bad = subprocess.run([str(script), "plan", *replace_option(PAPER, "--u-max", "-1")],
                         capture_output=True, text=True, check=False)
    assert bad.returncode == 2
    assert bad.stderr.count("\n") == 1 and bad.stderr.startswith("somersault: error: ")
    assert "u_max" in bad.stderr and "-1" in bad.stderr


def test_plan_with_a_final_time(capsys):
    assert main(["plan", *PAPER, "--final-time", "2.2", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert abs(data["T"] - 2.2) <= 1e-12 and data["u_max"] < 4.0
    assert main(["plan", *PAPER, "--final-time", "2.2", "--method", "min-effort"]) == 0
    out = capsys.readouterr().out
    assert "effort" in out and "2.200000" in out
    assert main(["plan", *PAPER, "--method", "min-effort"]) == 2  # without a final time
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "final_time" in err
    assert main(["plan", *PAPER, "--final-time", "-1"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "final_time" in err and "-1" in err


def test_a_plan_that_misses_in_simulation_exits_1_with_one_line(capsys, tmp_path):
    # Three coinciding CGs but for a tiny body inertia: near ψ = (π, π) the
    # inertia almost vanishes, and the closed forms and the simulation part.
    nearly_singular = body_file(tmp_path, "M = 40.0\nm1 = 10.0\nm2 = 15.0\nl1 = 0.3\n"
                                          "l2 = 0.3\nr = 0.3\nJ = 1e-6\nJ1 = 0.0\nJ2 = 0.0\n")
    args = replace_option(replace_option(PAPER, "--body", nearly_singular),
                          "--target", "3.1415", "3.1415", "7.853981633974483")
    status, out, err = run(capsys, "plan", *args, "--modulo-2pi", "--json")
    assert status == 1
    assert max(abs(e) for e in json.loads(out)["final_error"]) > 1e-6
    assert err.count("\n") == 1 and err.startswith("somersault: error: ")
    # The same body away from that posture lands.
    status, out, err = run(capsys, "plan", *replace_option(args, "--target", "3", "3", "7.85"),
                           "--modulo-2pi", "--json")
    assert status == 0 and err == ""


def test_absurd_numbers_are_refused_in_one_line(tmp_path):
    # Numbers that would overflow inside NumPy are refused by their range first.
    for args in (replace_option(PAPER, "--momentum", "1e308"),
                 replace_option(PAPER, "--u-max", "1e-308"),
                 replace_option(PAPER, "--target", "0", "0", "1e300")):
        done = subprocess.run([sys.executable, "-m", "somersault", "plan", *args],
                              capture_output=True, text=True, check=False)
        assert done.returncode == 2, (args, done.stderr)
        assert done.stderr.count("\n") == 1 and done.stderr.startswith("somersault: error: ")
        assert "must" in done.stderr and "Warning" not in done.stderr


def test_a_reader_that_leaves_early_gets_no_error_line():
    read_end, write_end = os.pipe()
    os.close(read_end)  # every write to stdout now fails with EPIPE
    try:
        done = subprocess.run([sys.executable, "-m", "somersault", "plan", *PAPER],
                              stdout=write_end, stderr=subprocess.PIPE, text=True, check=False)
    finally:
        os.close(write_end)
    assert done.returncode == 1
    assert done.stderr == ""


@pytest.mark.parametrize("request_, message", [
    # Two bang arcs out and back (a turn added to θ = −1): the joints' two end
    # conditions are one, and CasADi counts more equalities than variables.
    (["--momentum", "70", "--u-max", "1", "--x0", "0", "0", "0", "--target", "0", "0", "-1",
      "--modulo-2pi"], "NLP is overconstrained"),
])
def test_casadis_messages_go_to_the_log_not_to_stderr(capfd, caplog, request_, message):
    # CasADi writes its warnings to stderr itself; the method reports the solvers'
    # statuses, and keeps the messages in the somersault.time_optimal logger.
    with caplog.at_level("DEBUG", logger="somersault.time_optimal"):
        status = main(["plan", "--body", "nam2003", *request_, "--method", "time-optimal",
                       "--json"])
    captured = capfd.readouterr()
    assert status == 0 and json.loads(captured.out)["T"] > 0
    # Only the method's progress lines reach stderr.
    lines = captured.err.splitlines()
    assert lines and all(line.startswith("somersault: time-optimal: ") for line in lines)
    assert any(message in record.getMessage() for record in caplog.records)
