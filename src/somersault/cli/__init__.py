"""Command line (the top layer): ``somersault``, a thin layer over the public API.

Exit statuses (:mod:`somersault.cli.status`): 0 done; 1 a result that does
not hold, with one line saying so (``plan``: the independent simulation
misses the target by more than :data:`LANDING_TOLERANCE`, or
:data:`LANDING_RTOL` of a longer sweep; ``verify``: FAIL; ``reproduce``: a
value that disagrees with the paper); 2 bad input; 3 a target (or a dive) the
method cannot reach; 4 a computation that failed (an optimiser, the
simulation, the physics engine, a missing extra); 130 interrupted (Ctrl-C).
Errors are one line on stderr. Long work shows its phases on stderr
(``--quiet`` keeps only warnings); ``--json`` prints one JSON object on
stdout.

The modules: :mod:`~somersault.cli.parsing` (the arguments' grammar and the
parser), :mod:`~somersault.cli.commands` (what each command does),
:mod:`~somersault.cli.interrupts` (Ctrl-C).
"""

from __future__ import annotations

import contextlib
import logging
import os
import sys
import warnings
from typing import Sequence

from .._namespace import public_dir
from ..errors import (BodyFileError, InvalidInputError, SomersaultError, UnreachableTargetError,
                      quoted)
from .commands import COMMANDS
from .interrupts import interrupted, watch_interrupts
from .parsing import Usage, parse, parse_angle, parse_number
from .parsing import build_parser as _build_parser
from .status import (EXIT_FAILED, EXIT_INTERRUPTED, EXIT_MISSED, EXIT_UNREACHABLE, EXIT_USAGE,
                     LANDING_RTOL, LANDING_TOLERANCE)

__all__ = ["main", "build_parser", "parse_number", "parse_angle", "EXIT_USAGE", "EXIT_MISSED",
           "EXIT_UNREACHABLE", "EXIT_FAILED", "EXIT_INTERRUPTED", "LANDING_TOLERANCE",
           "LANDING_RTOL"]


def build_parser():
    """The argument parser of the ``somersault`` command, each command wired to its function."""
    return _build_parser(COMMANDS)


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
        args = parse(parser, argv)
    except SystemExit as exit_:  # usage errors (status 2), --help and --version (status 0)
        return int(exit_.code or 0)
    except KeyboardInterrupt:
        return interrupted()
    if args.command is None:
        parser.print_help()
        print("somersault: error: a command is required", file=sys.stderr)
        return EXIT_USAGE
    watch = watch_interrupts()
    progress = logging.StreamHandler(sys.stderr)
    progress.setFormatter(logging.Formatter("somersault: %(message)s"))
    progress.setLevel(logging.WARNING if args.quiet else logging.INFO)
    package = logging.getLogger("somersault")
    level = package.level
    package.addHandler(progress)
    package.setLevel(logging.INFO)
    error_line = None
    try:
        # Numerical warnings (overflow on absurd inputs, say) would add lines to
        # stderr; the outcome is reported in the one error line, or in the result.
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            status = args.run(args)
    except BrokenPipeError:
        # The reader left early (``somersault reproduce | head``): stop quietly,
        # as Unix tools do, and keep Python from complaining at exit.
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        status = 1
    except KeyboardInterrupt:
        return interrupted()
    except Usage as error:
        status, error_line = EXIT_USAGE, str(error)
    except (SomersaultError, OSError) as error:
        # OSError: a file the user named cannot be read or written.
        status, error_line = _status(error), " ".join(str(error).split())
    finally:
        package.removeHandler(progress)
        package.setLevel(level)
        watch.stop()
    if watch.received:
        # A Ctrl-C whose KeyboardInterrupt a library swallowed: the command went
        # on (and may have failed for it), but it was interrupted all the same.
        return interrupted()
    if error_line is not None:
        print(f"somersault: error: {error_line}", file=sys.stderr)
    return status


def _status(error: Exception) -> int:
    """The exit status of an error (see :data:`EXIT_USAGE` and the others)."""
    if isinstance(error, UnreachableTargetError):
        return EXIT_UNREACHABLE
    if isinstance(error, (InvalidInputError, BodyFileError, OSError)):
        return EXIT_USAGE
    return EXIT_FAILED


__dir__ = public_dir(__all__)
