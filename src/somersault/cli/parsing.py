"""Command line (the top layer): the grammar of its arguments and the parser.

Angles are read as a user writes them: ``-0.5``, ``pi``, ``-pi/2``,
``2.5pi``, ``3*pi/4``, ``-90deg`` (parsed by a small grammar of ASCII
numbers, never evaluated). Each option's values are attached to it before
argparse sees them, so that values starting with a minus sign are values.
"""

from __future__ import annotations

import argparse
import difflib
import math
import re
from typing import Callable, Sequence

from .. import __version__
from .._namespace import public_dir
from ..body import PRESETS
from ..errors import quoted
from ..planners import METHODS
from .status import EXIT_USAGE

__all__ = ["parse_number", "parse_angle", "build_parser", "REQUIRED", "Usage", "parse"]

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
                             "M, m1, m2, l1, l2, J, J1, J2 and r or d1, d2 (SI units); default "
                             "nam2003")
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


def _add_human(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--human", choices=("male", "female"), metavar="SEX",
                        help="draw the body as a human (male or female proportions of de "
                             "Leva 1996) to its segments' sizes, not as a stick figure")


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


def _add_dive_postures(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--somersaults", type=parse_number, default=1.5, metavar="N",
                        help="turns along the momentum (default 1.5)")
    parser.add_argument("--takeoff-posture", type=_vector(parse_angle, ("PSI1", "PSI2", "THETA")),
                        default=(-0.5, 0.0, -0.5 * math.pi), metavar="PSI1 PSI2 THETA",
                        help="rad (default: the paper's, -0.5 0 -pi/2)")
    parser.add_argument("--entry-joints", type=_vector(parse_angle, ("PSI1", "PSI2")),
                        default=(0.0, 0.0), metavar="PSI1 PSI2", help="rad (default 0 0)")


#: Options each command needs, by command (checked after parsing, so that a
#: mistyped option is reported as unknown, not as a missing one).
REQUIRED = {
    "plan": ("momentum", "u_max", "x0", "target"),
    "verify": ("momentum", "u_max", "x0", "target"),
    "plot": ("momentum", "u_max", "x0", "target"),
    "animate": ("momentum", "u_max", "x0", "target"),
    "dive": ("u_max", "drop", "takeoff_velocity"),
    "robustness": (),
    "reproduce": (),
    "body": (),
}


def build_parser(commands_run: dict[str, Callable] | None = None) -> argparse.ArgumentParser:
    """The argument parser of the ``somersault`` command.

    ``commands_run`` maps each command's name to the function that runs it
    (set as the parsed namespace's ``run``).
    """
    parser = _Parser(prog="somersault",
                     description="Plan, verify and show the reorientation of a free-flying "
                                 "three-link body (Nam & So 2003).",
                     epilog="Angles: -0.5, pi, -pi/2, 2.5pi, 3*pi/4 or -90deg. "
                            "Run 'somersault COMMAND --help' for a command's options. "
                            "Exit status: 0 done, 1 the plan misses in simulation (or verify "
                            "FAILs), 2 bad input, 3 target out of reach, 4 a computation "
                            "failed, 130 interrupted.")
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
    plan_parser.add_argument("--lower-bound", action="store_true",
                             help="also prove a lower bound on the request's minimum time "
                                  "(somersault.lower_bound; about 0.1-2 s)")

    verify_parser = commands.add_parser(
        "verify", parents=[body, motion, as_json, quiet],
        help="run a plan in an independent physics engine (MuJoCo) and compare")
    from ..verification import ENGINES  # noqa: PLC0415  (light: the engines load when run)

    verify_parser.add_argument("--engine", default="mujoco", choices=sorted(ENGINES),
                               help="physics engine (default: mujoco)")
    verify_parser.add_argument("--accurate", action="store_true",
                               help="the accurate setting (0.2 ms steps, stiffer servo)")
    _add_flight(verify_parser, gravity=0.0, required=" (default 0)")
    verify_parser.add_argument("--timestep", type=parse_number, metavar="H",
                               help="largest engine step, s")
    verify_parser.add_argument("--stiffness", type=parse_number, metavar="OMEGA",
                               help="servo bandwidth, rad/s")

    dive = commands.add_parser("dive", parents=[body, as_json, quiet],
                               help="a dive that lands its entry posture at the flight time")
    dive.add_argument("--drop", type=parse_number, metavar="H",
                      help="CG height at takeoff above the CG at entry, m (10 for a 10 m "
                           "platform) (required)")
    _add_flight(dive, gravity=9.81, required=" (required)")
    _add_dive_postures(dive)
    from ..dive import DIVE_METHODS  # noqa: PLC0415  (light)

    dive.add_argument("--method", choices=DIVE_METHODS,
                      help="planning method: " + ", ".join(DIVE_METHODS)
                           + " (default bang-bang); not with --solve-for momentum")
    dive.add_argument("--solve-for", choices=["momentum"],
                      help="find the least momentum that makes the dive possible in its flight "
                           "time (time-optimal trials; --momentum then only gives the sign)")
    dive.add_argument("--compare-shapes", action="store_true",
                      help="compare the two-switch plan's Z shape with a pike within the joint "
                           "ranges: least momentum, fastest T, joint excursion (with --out, "
                           "also the figure shapes.png); not with --method or --solve-for")
    dive.add_argument("--out", help="write the dive's animation (GIF, and MP4) into this folder")
    _add_human(dive)

    robust = commands.add_parser(
        "robustness", parents=[as_json, quiet],
        help="perturbed dives on a MuJoCo robot with motors and sensors: open loop vs the "
             "feedback controller")
    robust.add_argument("--body", default="nam2003",
                        help="the nominal body: a preset or a TOML file (default nam2003)")
    robust.add_argument("--momentum", type=parse_number, default=75.0, metavar="P0",
                        help="nominal angular momentum about the CG, kg·m²/s (default 75)")
    robust.add_argument("--u-max", type=parse_number, default=5.0, metavar="RATE",
                        help="joint speed bound, rad/s (default 5)")
    robust.add_argument("--drop", type=parse_number, default=10.0, metavar="H",
                        help="CG height at takeoff above the CG at entry, m (default 10)")
    robust.add_argument("--takeoff-velocity", type=parse_number, default=5.0, metavar="VZ",
                        help="vertical velocity of the CG at takeoff, m/s (default 5)")
    _add_dive_postures(robust)
    robust.add_argument("--trials", type=_integer, default=100, metavar="N",
                        help="perturbed dives (default 100)")
    robust.add_argument("--seed", type=_integer, default=0, metavar="S", help="default 0")
    robust.add_argument("--perturbation", type=parse_number, default=0.10, metavar="F",
                        help="relative size of the mass, inertia and momentum draws; lengths "
                             "at 0.3 F (default 0.10)")
    robust.add_argument("--reversal-time", type=parse_number, default=0.05, metavar="S",
                        help="s for the motors to reverse a joint from -u_max to +u_max: sets "
                             "their torque limits (default 0.05)")
    robust.add_argument("--latency", type=parse_number, default=0.002, metavar="S",
                        help="the sensors' latency, s (default 0.002)")
    robust.add_argument("--jobs", type=_integer, metavar="J",
                        help="processes (default: the machine's cores)")
    robust.add_argument("--out", help="write the figures into this folder: the landing errors' "
                                      "CDF, the success rate at 5, 10, 15, 20 %% and one dive")
    robust.add_argument("--dpi", type=_integer, default=300,
                        help="resolution of the PNG figures, 50 to 1200 (default 300)")

    about = commands.add_parser("body", parents=[as_json, quiet],
                                help="a body's parameters, its inertia over postures and its "
                                     "joint ranges; writes its TOML file")
    source = about.add_mutually_exclusive_group()
    source.add_argument("--body", default=None,
                        help=f"preset ({', '.join(sorted(PRESETS))}) or a TOML file "
                             "(default nam2003)")
    source.add_argument("--yeadon", metavar="FILE",
                        help="a yeadon measurement file, lumped into three links (needs the "
                             "human extra)")
    source.add_argument("--height", type=parse_number, metavar="H",
                        help="a human of this height (m), with --mass and --sex, from de "
                             "Leva's (1996) segment parameters")
    about.add_argument("--mass", type=parse_number, metavar="M",
                       help="the human's mass (kg), with --height")
    about.add_argument("--sex", choices=("male", "female"), help="with --height")
    about.add_argument("--toml", metavar="OUT", help="write the body's TOML file here")

    commands.add_parser(
        "reproduce", parents=[figures, no_mp4, quiet],
        help="the paper's example: every figure, the animation and report.md")

    commands.add_parser("plot", parents=[body, motion, figures, quiet],
                        help="Figs. 2-5(c) for any plan, as PNG and SVG")

    animate = commands.add_parser("animate", parents=[body, motion, no_mp4, quiet],
                                  help="an animation of any plan (GIF, and MP4)")
    animate.add_argument("--out", default="out", help="output folder (default: ./out)")
    _add_human(animate)
    for name, command in parser.commands.items():
        if commands_run is not None:
            command.set_defaults(run=commands_run[name])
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


class Usage(Exception):
    """A usage error found after parsing: one line, exit status 2."""


def parse(parser: argparse.ArgumentParser, argv: Sequence[str]) -> argparse.Namespace:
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


__dir__ = public_dir(__all__)
