"""The ``somersault`` command line: a thin layer over the public API.

Exit statuses: 0 done; 1 a result that does not hold, with one line saying
so (``plan``: the independent simulation misses the target by more than
:data:`LANDING_TOLERANCE`, or :data:`LANDING_RTOL` of a longer sweep;
``verify``: FAIL; ``reproduce``: a value that disagrees with the paper); 2 bad
input, one line on stderr; 130 interrupted (Ctrl-C). Long work shows its
phases on stderr (``--quiet`` keeps only warnings); ``--json`` prints one
JSON object on stdout.

Angles are read as a user writes them: ``-0.5``, ``pi``, ``-pi/2``,
``2.5pi``, ``3*pi/4``, ``-90deg`` (parsed by a small grammar of ASCII
numbers, never evaluated).
"""

from __future__ import annotations

import argparse
import contextlib
import difflib
import json
import logging
import math
import os
import re
import signal
import sys
import threading
import warnings
from pathlib import Path
from typing import Callable, Sequence

from . import __version__
from ._namespace import public_dir
from .body import PRESETS, Body
from .errors import SomersaultError, quoted, require
from .planners import METHODS, plan

__all__ = ["main", "build_parser", "parse_number", "parse_angle", "EXIT_USAGE", "EXIT_MISSED",
           "EXIT_INTERRUPTED", "LANDING_TOLERANCE", "LANDING_RTOL"]

EXIT_USAGE = 2
EXIT_MISSED = 1
EXIT_INTERRUPTED = 130
#: Largest simulated final error (rad) that ``somersault plan`` accepts as a landing,
#: or :data:`LANDING_RTOL` of the angle the motion sweeps where that is larger.
LANDING_TOLERANCE = 1e-6
#: Relative part of the landing tolerance: a motion that sweeps 1e5 rad or more (tens of
#: thousands of turns) is held to 1e-10 of its sweep, near what doubles resolve.
LANDING_RTOL = 1e-10

# -- numbers and angles as a user writes them ------------------------------------

_NUMBER = r"(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
_NUMBER_TEXT = re.compile(rf"[-+]?(?:{_NUMBER}|inf|infinity|nan)", re.ASCII | re.IGNORECASE)
_ANGLE_TEXT = re.compile(
    rf"(?P<sign>[-+]?)(?:(?:(?P<factor>{_NUMBER})\s*\*?\s*)?(?P<pi>pi|π)|(?P<number>{_NUMBER}"
    r"|inf|infinity|nan))(?:\s*/\s*(?P<divisor>" + _NUMBER + r"))?\s*(?P<degrees>deg|°)?",
    re.ASCII | re.IGNORECASE)


def parse_number(text: str) -> float:
    """A number written in ASCII (``70``, ``-1.5e3``, ``inf``): argparse's ``type`` for numbers.

    Digits of other scripts are refused, and so is anything ``float`` would
    read but a user does not write (``1_000``, surrounding spaces).
    """
    if not _NUMBER_TEXT.fullmatch(text):
        raise argparse.ArgumentTypeError(f"not a number: {quoted(text)}")
    return float(text)


def parse_angle(text: str) -> float:
    """An angle in rad: a number, a multiple or fraction of pi, or degrees (``-90deg``).

    ``pi``, ``-pi/2``, ``2.5pi``, ``3*pi/4``, ``-0.5``, ``90deg``, ``-1.5e-3``.
    """
    match = _ANGLE_TEXT.fullmatch(text.strip())
    if not match or (match["pi"] and match["degrees"]):
        raise argparse.ArgumentTypeError(
            f"not an angle: {quoted(text)} (write e.g. -0.5, pi, -pi/2, 2.5pi, 3*pi/4 or -90deg)")
    value = (float(match["factor"] or 1.0) * math.pi if match["pi"]
             else float(match["number"]))
    if match["divisor"] is not None:
        divisor = float(match["divisor"])
        if divisor == 0.0:
            raise argparse.ArgumentTypeError(f"not an angle: {quoted(text)} divides by zero")
        value /= divisor
    if match["degrees"]:
        value = math.radians(value)
    return -value if match["sign"] == "-" else value


def _vector(parse: Callable[[str], float], names: Sequence[str]) -> Callable[[str], tuple]:
    """argparse's ``type`` for an option of several values (given as one, see :func:`_attached`)."""
    def read(text: str) -> tuple[float, ...]:
        parts = text.split()
        if len(parts) != len(names):
            raise argparse.ArgumentTypeError(
                f"expected {len(names)} values ({' '.join(names)}), got {len(parts)}")
        return tuple(parse(part) for part in parts)

    return read


def _integer(text: str) -> int:
    if not re.fullmatch(r"[-+]?\d{1,18}", text, re.ASCII):
        raise argparse.ArgumentTypeError(f"not an integer: {quoted(text)}")
    return int(text)


# -- the parser ------------------------------------------------------------------


class _Parser(argparse.ArgumentParser):
    """argparse that reports a usage error in one line (no usage dump) and never abbreviates.

    It also records how many values each of its options takes (:attr:`arity`,
    parents' options included): one per word of the metavar, none for a flag.
    """

    def __init__(self, *args, **kwargs):
        kwargs.setdefault("allow_abbrev", False)
        self.arity: dict[str, int] = {}
        super().__init__(*args, **kwargs)
        for parent in kwargs.get("parents", ()):
            self.arity.update(parent.arity)

    def add_argument(self, *names, **kwargs):
        action = super().add_argument(*names, **kwargs)
        words = len(action.metavar.split()) if isinstance(action.metavar, str) else 1
        self.arity.update(dict.fromkeys(action.option_strings, 0 if action.nargs == 0 else words))
        return action

    def error(self, message: str) -> None:  # type: ignore[override]
        # argparse quotes what it could not read in full: cut long quotations.
        message = re.sub(r"'([^']{80})[^']+'", lambda m: f"'{m.group(1)[:79]}…'", message)
        self.exit(EXIT_USAGE, f"somersault: error: {message}\n")


def _option_parent(*adders: Callable[[argparse.ArgumentParser], None]) -> _Parser:
    parent = _Parser(add_help=False)
    for add in adders:
        add(parent)
    return parent


def _add_body(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--body", default="nam2003",
                        help=f"preset ({', '.join(sorted(PRESETS))}) or a TOML file with the keys "
                             "M, m1, m2, l1, l2, r, J, J1, J2 (SI units); default nam2003")
    parser.add_argument("--momentum", type=parse_number, metavar="P0",
                        help="angular momentum P0 about the CG, kg·m²/s (required)")
    parser.add_argument("--u-max", type=parse_number, metavar="RATE",
                        help="joint speed bound, rad/s (required)")


def _add_motion(parser: argparse.ArgumentParser) -> None:
    names = ("PSI1", "PSI2", "THETA")
    parser.add_argument("--x0", type=_vector(parse_angle, names), metavar=" ".join(names),
                        help="initial state, rad, e.g. -0.5 0 -pi/2 (required)")
    parser.add_argument("--target", type=_vector(parse_angle, names), metavar=" ".join(names),
                        help="target state, rad, e.g. 0 0 2.5pi; the angle is absolute "
                             "(3pi = 1.5 somersaults) (required)")
    parser.add_argument("--modulo-2pi", action="store_true",
                        help="allow the target angle to be shifted by whole turns")
    parser.add_argument("--method", default="bang-bang", choices=sorted(METHODS),
                        help="planning method: " + ", ".join(sorted(METHODS))
                             + " (default bang-bang, the paper's two-switch plan)")
    parser.add_argument("--final-time", type=parse_number, metavar="T",
                        help="prescribed final time, s (bang-bang lowers its joint speed to meet "
                             "it; required by min-effort)")


def _add_quiet(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--quiet", action="store_true",
                        help="no progress lines on stderr (warnings and errors still show)")


def _add_json(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--json", action="store_true", help="print one JSON object on stdout")


def _add_figures(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--out", default="out", help="output folder (default: ./out)")
    parser.add_argument("--dpi", type=_integer, default=300,
                        help="resolution of the PNG figures, 50 to 1200 (default 300)")


def _add_no_mp4(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--no-mp4", action="store_true", help="write the GIF only")


def _add_flight(parser: argparse.ArgumentParser, *, gravity: float, required: str) -> None:
    parser.add_argument("--takeoff-velocity", type=parse_number, metavar="VZ",
                        help=f"vertical velocity of the CG at takeoff, m/s, up positive{required}")
    parser.add_argument("--horizontal-velocity", type=parse_number, metavar="VX",
                        help="horizontal velocity of the CG, m/s (default "
                             + ("0" if gravity == 0.0 else "that of somersault.dive.Flight, "
                                "which clears the platform") + ")")
    parser.add_argument("--gravity", type=parse_number, default=gravity, metavar="G",
                        help=f"gravity, m/s² (default {gravity:g}"
                             + (": free space; the rotation must not change with it)"
                                if gravity == 0.0 else ")"))


#: Options each command needs, by command (checked after parsing, so that a
#: mistyped option is reported as unknown, not as a missing one).
REQUIRED = {
    "plan": ("momentum", "u_max", "x0", "target"),
    "verify": ("momentum", "u_max", "x0", "target"),
    "plot": ("momentum", "u_max", "x0", "target"),
    "animate": ("momentum", "u_max", "x0", "target"),
    "dive": ("u_max", "drop", "takeoff_velocity"),
    "reproduce": (),
}


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``somersault`` command."""
    parser = _Parser(prog="somersault",
                     description="Plan, verify and show the reorientation of a free-flying "
                                 "three-link body (Nam & So 2003).",
                     epilog="Angles: -0.5, pi, -pi/2, 2.5pi, 3*pi/4 or -90deg. "
                            "Run 'somersault COMMAND --help' for a command's options.")
    parser.add_argument("--version", action="version", version=f"somersault {__version__}",
                        help="print the version and exit")
    commands = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser,
                                     title="commands")
    parser.commands = commands.choices  # command name → its parser
    quiet, as_json = _option_parent(_add_quiet), _option_parent(_add_json)
    body, motion = _option_parent(_add_body), _option_parent(_add_motion)
    figures, no_mp4 = _option_parent(_add_figures), _option_parent(_add_no_mp4)

    plan_parser = commands.add_parser("plan", parents=[body, motion, as_json, quiet],
                                      help="plan a motion and prove it by simulation")
    plan_parser.set_defaults(run=_cmd_plan)

    verify_parser = commands.add_parser(
        "verify", parents=[body, motion, as_json, quiet],
        help="run a plan in an independent physics engine (MuJoCo) and compare")
    from .verification import ENGINES  # noqa: PLC0415  (light: the engines load when run)

    verify_parser.add_argument("--engine", default="mujoco", choices=sorted(ENGINES),
                               help="physics engine (default: mujoco)")
    verify_parser.add_argument("--accurate", action="store_true",
                               help="the accurate setting (0.2 ms steps, stiffer servo)")
    _add_flight(verify_parser, gravity=0.0, required=" (default 0)")
    verify_parser.add_argument("--timestep", type=parse_number, metavar="H",
                               help="largest engine step, s")
    verify_parser.add_argument("--stiffness", type=parse_number, metavar="OMEGA",
                               help="servo bandwidth, rad/s")
    verify_parser.set_defaults(run=_cmd_verify)

    dive = commands.add_parser("dive", parents=[body, as_json, quiet],
                               help="a dive that lands its entry posture at the flight time")
    dive.add_argument("--drop", type=parse_number, metavar="H",
                      help="CG height at takeoff above the CG at entry, m (10 for a 10 m "
                           "platform) (required)")
    _add_flight(dive, gravity=9.81, required=" (required)")
    dive.add_argument("--somersaults", type=parse_number, default=1.5, metavar="N",
                      help="turns along the momentum (default 1.5)")
    dive.add_argument("--takeoff-posture", type=_vector(parse_angle, ("PSI1", "PSI2", "THETA")),
                      default=(-0.5, 0.0, -0.5 * math.pi), metavar="PSI1 PSI2 THETA",
                      help="rad (default: the paper's, -0.5 0 -pi/2)")
    dive.add_argument("--entry-joints", type=_vector(parse_angle, ("PSI1", "PSI2")),
                      default=(0.0, 0.0), metavar="PSI1 PSI2", help="rad (default 0 0)")
    from .dive import DIVE_METHODS  # noqa: PLC0415  (light)

    dive.add_argument("--method", choices=DIVE_METHODS,
                      help="planning method: " + ", ".join(DIVE_METHODS)
                           + " (default bang-bang); not with --solve-for momentum")
    dive.add_argument("--solve-for", choices=["momentum"],
                      help="find the least momentum that makes the dive possible in its flight "
                           "time (time-optimal trials; --momentum then only gives the sign)")
    dive.add_argument("--out", help="write the dive's animation (GIF, and MP4) into this folder")
    dive.set_defaults(run=_cmd_dive)

    reproduce = commands.add_parser(
        "reproduce", parents=[figures, no_mp4, quiet],
        help="the paper's example: every figure, the animation and report.md")
    reproduce.set_defaults(run=_cmd_reproduce)

    plot = commands.add_parser("plot", parents=[body, motion, figures, quiet],
                               help="Figs. 2-5(c) for any plan, as PNG and SVG")
    plot.set_defaults(run=_cmd_plot)

    animate = commands.add_parser("animate", parents=[body, motion, no_mp4, quiet],
                                  help="an animation of any plan (GIF, and MP4)")
    animate.add_argument("--out", default="out", help="output folder (default: ./out)")
    animate.set_defaults(run=_cmd_animate)
    return parser


def _attached(argv: Sequence[str], commands: dict[str, _Parser]) -> list[str]:
    """``argv`` with each option's values attached to it (``--x0 -0.5 0 -pi/2`` → one token).

    An option's values may begin with a minus sign (``-pi/2``, ``-1e3``) that
    argparse would take for an option; attached as ``--x0=...``, they are
    values whatever they look like. Values are taken up to the option's count,
    stopping early at another option of the command.
    """
    tokens = list(argv)
    command = next((token for token in tokens if token in commands), None)
    counts = commands[command].arity if command is not None else {}
    out, index = [], 0
    while index < len(tokens):
        token = tokens[index]
        count = counts.get(token, 0)
        values = []
        while count and index + 1 + len(values) < len(tokens) and len(values) < count:
            following = tokens[index + 1 + len(values)]
            if following in counts or following == "--":
                break
            values.append(following)
        if values:
            out.append(f"{token}={' '.join(values)}")
        else:
            out.append(token)
        index += 1 + len(values)
    return out


# -- running a command -----------------------------------------------------------


def _make_plan(args: argparse.Namespace):
    body = Body.from_spec(args.body)
    return plan(body, args.x0, args.target, u_max=args.u_max, momentum=args.momentum,
                modulo_2pi=args.modulo_2pi, method=args.method, final_time=args.final_time)


def _print_table(rows: Sequence[tuple[str, str]]) -> None:
    width = max(len(name) for name, _ in rows)
    for name, value in rows:
        print(f"{name:<{width}}  {value}")


def _print_files(files: Sequence[Path], out: str) -> None:
    print(f"wrote {len(files)} files to {Path(out).resolve()}:")
    for path in files:
        print(f"  {path.name}")


def _warn(message: str) -> None:
    print(f"somersault: warning: {message}", file=sys.stderr)


def _cmd_plan(args: argparse.Namespace) -> int:
    the_plan = _make_plan(args)
    simulation = the_plan.simulate()
    summary = {**the_plan.summary(), "final_error": [float(e) for e in simulation.final_error]}
    _warn_uncertified(the_plan)
    if args.json:
        print(json.dumps(summary))
        return _landing_status(simulation)
    rows = the_plan.rows()
    if args.final_time is not None and the_plan.u_max < args.u_max:  # the two-switch plan
        lowered = ("joint speed [rad/s]", f"{the_plan.u_max:.6f}   (lowered from u_max = "
                                          f"{args.u_max:g} to meet the final time)")
        labels = [name for name, _ in rows]
        if lowered[0] in labels:
            rows[labels.index(lowered[0])] = lowered
        else:
            rows.insert(2, lowered)
    rows.append(("final error, simulated [rad]",
                 " ".join(f"{e:.3e}" for e in simulation.final_error)))
    _print_table(rows)
    return _landing_status(simulation)


def _warn_uncertified(the_plan) -> None:
    check = getattr(the_plan, "pontryagin", None)
    if check is not None and not check.holds:
        _warn(f"the time-optimal motion lands, but Pontryagin's conditions do not hold to "
              f"{check.tolerance:g} (sign {check.sign_violation:.1e}, switches "
              f"{check.switch_residual:.1e}): it is not certified time-optimal")


def _landing_status(simulation) -> int:
    """0 if the independent simulation lands on the target, else 1 with one line on stderr."""
    tolerance = max(LANDING_TOLERANCE, LANDING_RTOL * simulation.sweep)
    if simulation.max_final_error <= tolerance:
        return 0
    print(f"somersault: error: the simulated final error {simulation.max_final_error:.3g} rad "
          f"exceeds {tolerance:.3g} rad: the plan does not land on the target",
          file=sys.stderr)
    return EXIT_MISSED


def _presentation(purpose: str):
    """The presentation layer, imported only when a command draws something."""
    for module in ("matplotlib", "PIL"):
        require(module, "figures", purpose)
    from . import report  # noqa: PLC0415  (imported when used)

    return report


def _print_comparison(rows) -> None:
    print("Nam & So (2003), section 5: paper vs computed (body J = 1.054 kg·m² is fitted, "
          "docs/paper-notes.md §5)")
    print(f"{'quantity':<12} {'paper':>10} {'computed':>22} {'difference':>12}")
    for row in rows:
        print(f"{row.quantity + ' [' + row.unit + ']':<12} {row.paper:>10.4f} "
              f"{row.computed:>22.15g} {row.difference:>12.3e}"
              f"{'' if row.agrees else '   DISAGREES'}")


def _cmd_reproduce(args: argparse.Namespace) -> int:
    report = _presentation("somersault reproduce")
    result = report.reproduce(args.out, mp4=not args.no_mp4, dpi=args.dpi)
    _print_comparison(result.rows)
    print()
    _print_files(result.files, args.out)
    return 0 if result.agrees else EXIT_MISSED


def _cmd_plot(args: argparse.Namespace) -> int:
    report = _presentation("somersault plot")
    the_plan = _make_plan(args)
    _print_files(report.write_figures(the_plan, args.out, dpi=args.dpi), args.out)
    return 0


def _cmd_animate(args: argparse.Namespace) -> int:
    report = _presentation("somersault animate")
    the_plan = _make_plan(args)
    _print_files(report.write_animation(the_plan, args.out, stem="animation",
                                        mp4=not args.no_mp4), args.out)
    return 0


def _cmd_verify(args: argparse.Namespace) -> int:
    from .verification import VerificationError, verify  # noqa: PLC0415  (imported when used)

    the_plan = _make_plan(args)
    settings = {"accurate": args.accurate, "gravity": args.gravity,
                "takeoff_velocity": (args.horizontal_velocity or 0.0,
                                     args.takeoff_velocity or 0.0)}
    if args.timestep is not None:
        settings["timestep"] = args.timestep
    if args.stiffness is not None:
        settings["stiffness"] = args.stiffness
    try:
        result = verify(the_plan.body, the_plan, engine=args.engine, **settings)
    except VerificationError as error:
        message = " ".join(str(error).split())
        if args.json:
            print(json.dumps({"engine": args.engine, "method": the_plan.method,
                              "T": the_plan.T, "passed": False, "failure": message}))
        else:
            print(f"FAIL: {message}")
        return EXIT_MISSED
    tolerance = result.settings["model_tolerance"]
    summary = {"method": the_plan.method, "T": the_plan.T, "passed": True, **result.summary()}
    if args.json:
        print(json.dumps(summary))
        return 0
    rows = [
        ("engine", result.engine),
        ("method", the_plan.method),
        ("T [s]", f"{the_plan.T:.6f}"),
        ("theta_error [rad]", f"{result.theta_error:.3e}   (engine theta(T) - target)"),
        ("final_error [rad]", " ".join(f"{e:.3e}" for e in result.final_error)),
        ("momentum_drift", f"{result.momentum_drift:.3e}   (largest relative change)"),
        ("initial momentum [kg m^2/s]", f"{result.initial_momentum:.9g}"),
        ("joint_tracking_error [rad]", f"{result.joint_tracking_error:.3e}"),
        ("drive_lag [rad]", f"{result.drive_lag:.3e}   (eq. 2 along the engine's joints - plan)"),
        ("model_discrepancy [rad]", f"{result.model_discrepancy:.3e}   (engine - eq. 2, same joints)"),
        ("simulated theta error [rad]", f"{result.simulated_theta_error:.3e}"),
        ("steps, wall time", f"{result.steps}, {result.wall_time:.3f} s"),
        ("settings", ", ".join(f"{k}={v}" for k, v in result.settings.items()
                               if k in ("timestep", "stiffness", "damping_ratio", "gravity",
                                        "takeoff_velocity", "integrator", "min_inertia"))),
    ]
    _print_table(rows)
    print(f"PASS: {result.engine} follows eq. (2) along its own joint motion to "
          f"{result.model_discrepancy:.1e} rad (tolerance {tolerance:.0e}); it ends "
          f"{abs(result.theta_error):.1e} rad from the target angle, the drive's lag")
    return 0


def _cmd_dive(args: argparse.Namespace) -> int:
    from . import dive as dives  # noqa: PLC0415  (imported when used)

    if args.solve_for is None and args.momentum is None:
        raise _Usage("the following arguments are required: --momentum")
    if args.solve_for is not None and args.method is not None:
        raise _Usage("--method cannot be combined with --solve-for momentum: the least "
                     "momentum is found with the time-optimal method's trials")
    method = args.method or "bang-bang"
    flight_options = {} if args.horizontal_velocity is None else {
        "horizontal_velocity": args.horizontal_velocity}
    flight = dives.Flight(takeoff_velocity=args.takeoff_velocity, drop=args.drop,
                          gravity=args.gravity, **flight_options)
    momentum = 0.0 if args.momentum is None else args.momentum
    the_dive = dives.Dive(Body.from_spec(args.body), momentum, args.u_max, flight,
                          takeoff_posture=tuple(args.takeoff_posture),
                          entry_joints=tuple(args.entry_joints), somersaults=args.somersaults)
    if args.solve_for == "momentum":
        solution = dives.least_momentum(the_dive)
        summary = {"flight_time": the_dive.flight_time, "momentum": solution.momentum,
                   "minimum_time": solution.minimum_time, "margin": solution.margin,
                   "infeasible_below": solution.infeasible_below,
                   "iterations": solution.iterations}
        if args.json:
            print(json.dumps(summary))
        else:
            _print_table([
                ("flight time [s]", f"{the_dive.flight_time:.6f}"),
                ("least momentum [kg m^2/s]", f"{solution.momentum:.6g}" + (
                    "   (the limbs alone can do it)" if solution.infeasible_below is None
                    else f"   (not possible at {solution.infeasible_below:.6g})")),
                ("minimum time there [s]", f"{solution.minimum_time:.6f}"),
                ("margin [s]", f"{solution.margin:.3e}"),
            ])
        return 0
    planned = dives.plan_dive(the_dive, method=method)
    low, high = dives.feasible_range(the_dive, method)
    summary = {**planned.summary(), "feasible_range": [low, high]}
    files = []
    if args.out is not None:
        report = _presentation("somersault dive --out")
        files = report.write_animation(planned.plan, args.out, stem="dive", flight=flight,
                                       title=f"{args.somersaults:g} somersaults, "
                                             f"{method}, T = {planned.plan.T:.3f} s")
        summary["files"] = [str(path) for path in files]
    if args.json:
        print(json.dumps(summary))
        return 0
    rows = [
        ("method", planned.method),
        ("flight time [s]", f"{the_dive.flight_time:.6f}"),
        ("T [s]", f"{planned.plan.T:.6f}"),
        ("target [rad]", " ".join(f"{v:.6f}" for v in the_dive.target)),
        ("peak joint speed [rad/s]", f"{planned.peak_joint_speed:.6f}"),
        ("feasible range [s]", f"[{low:.6f}, {'none' if high is None else f'{high:.6f}'}]"),
        ("final error, simulated [rad]", " ".join(f"{e:.3e}" for e in planned.final_error)),
    ]
    rows += [("wrote", str(path)) for path in files]
    _print_table(rows)
    return 0


class _Usage(Exception):
    """A usage error found after parsing: one line, exit status 2."""


def _parse(parser: argparse.ArgumentParser, argv: Sequence[str]) -> argparse.Namespace:
    """Parse, then report unknown options (with a suggestion) before missing ones."""
    tokens = _attached(argv, parser.commands)
    args, unknown = parser.parse_known_args(tokens)
    known = parser.commands[args.command].arity if args.command else {}
    if unknown:
        first = unknown[0].split("=")[0]
        if first in known:  # an option of the command, given before it
            hint = f" ({first} goes after the command: somersault {args.command} {first} …)"
        else:
            close = difflib.get_close_matches(first, sorted(known), n=1)
            hint = f" (did you mean {close[0]}?)" if close and first.startswith("-") else ""
        parser.error(f"unrecognized arguments: {' '.join(unknown)}{hint}")
    if args.command is not None:
        missing = [f"--{name.replace('_', '-')}" for name in REQUIRED[args.command]
                   if getattr(args, name) is None]
        if missing:
            parser.error(f"the following arguments are required: {', '.join(missing)}")
    return args


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit status."""
    argv = sys.argv[1:] if argv is None else list(argv)
    with _escaping_output():
        if not all(isinstance(token, str) for token in argv):
            print(f"somersault: error: arguments must be text, got {quoted(argv)}",
                  file=sys.stderr)
            return EXIT_USAGE
        return _run(argv)


@contextlib.contextmanager
def _escaping_output():
    """stdout and stderr with backslash escapes for what their encoding cannot hold.

    Units (kg·m²), symbols (ψ, θ) and undecodable bytes of file names would
    otherwise end an ASCII or strict terminal's output with a traceback.
    """
    streams = [stream for stream in (sys.stdout, sys.stderr)
               if hasattr(stream, "reconfigure") and hasattr(stream, "errors")]
    before = [stream.errors for stream in streams]
    for stream in streams:
        stream.reconfigure(errors="backslashreplace")
    try:
        yield
    finally:
        for stream, errors in zip(streams, before):
            stream.reconfigure(errors=errors)


def _run(argv: list[str]) -> int:
    parser = build_parser()
    try:
        args = _parse(parser, argv)
    except SystemExit as exit_:  # usage errors (status 2), --help and --version (status 0)
        return int(exit_.code or 0)
    except KeyboardInterrupt:
        return _interrupted()
    if args.command is None:
        parser.print_help()
        print("somersault: error: a command is required", file=sys.stderr)
        return EXIT_USAGE
    stop_watching = _watch_interrupts()
    progress = logging.StreamHandler(sys.stderr)
    progress.setFormatter(logging.Formatter("somersault: %(message)s"))
    progress.setLevel(logging.WARNING if args.quiet else logging.INFO)
    package = logging.getLogger("somersault")
    level = package.level
    package.addHandler(progress)
    package.setLevel(logging.INFO)
    try:
        # Numerical warnings (overflow on absurd inputs, say) would add lines to
        # stderr; the outcome is reported in the one error line, or in the result.
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            return args.run(args)
    except BrokenPipeError:
        # The reader left early (``somersault reproduce | head``): stop quietly,
        # as Unix tools do, and keep Python from complaining at exit.
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 1
    except KeyboardInterrupt:
        return _interrupted()
    except _Usage as error:
        print(f"somersault: error: {error}", file=sys.stderr)
        return EXIT_USAGE
    except (SomersaultError, OSError) as error:
        # OSError: a file the user named cannot be read or written.
        message = " ".join(str(error).split())
        print(f"somersault: error: {message}", file=sys.stderr)
        return EXIT_USAGE
    finally:
        package.removeHandler(progress)
        package.setLevel(level)
        stop_watching()


def _interrupted() -> int:
    print("somersault: interrupted", file=sys.stderr)
    return EXIT_INTERRUPTED


#: Seconds a command may take to stop after Ctrl-C before it is ended outright.
INTERRUPT_GRACE = 2.0


def _watch_interrupts() -> Callable[[], None]:
    """End the process within :data:`INTERRUPT_GRACE` s of Ctrl-C, even inside a long C call.

    Python raises KeyboardInterrupt only between bytecodes, so an optimiser
    iterating in C for minutes (fatrop, after a stall) would hold a Ctrl-C
    until it returns. Python's signal handler also writes the signal's number
    to a wakeup file descriptor at once; a thread waits on it and, if the
    command has not stopped by itself within the grace time, prints the one
    line and ends the process with status 130 (no file is being written
    then: the optimisers write none). Returns the function that stops
    watching. Only the main thread can watch (and receives signals).
    """
    if threading.current_thread() is not threading.main_thread():
        return lambda: None
    read, write = os.pipe()
    os.set_blocking(write, False)
    try:
        previous = signal.set_wakeup_fd(write, warn_on_full_buffer=False)
    except ValueError:  # not the main interpreter
        os.close(read)
        os.close(write)
        return lambda: None
    done = threading.Event()

    def watch() -> None:
        while not done.is_set():
            try:
                received = os.read(read, 1)
            except OSError:
                return
            if not received:
                return
            if received[0] == signal.SIGINT and not done.wait(INTERRUPT_GRACE):
                # To the process's stderr itself: sys.stderr may be redirected to
                # catch a solver's messages at this moment.
                os.write(2, b"somersault: interrupted\n")
                os._exit(EXIT_INTERRUPTED)

    threading.Thread(target=watch, name="somersault interrupt watch", daemon=True).start()

    def stop() -> None:
        done.set()
        signal.set_wakeup_fd(previous)
        os.close(write)  # the watching thread's read returns empty and it ends
        os.close(read)

    return stop


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())

__dir__ = public_dir(__all__)
