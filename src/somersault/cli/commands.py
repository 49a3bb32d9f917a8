"""Command line (the top layer): what each command does, over the public API.

Each ``_cmd_*`` function (:data:`COMMANDS`) takes the parsed arguments and returns the exit
status (see :mod:`somersault.cli.status`); errors propagate as
:class:`~somersault.errors.SomersaultError` and are reported by
:func:`somersault.cli.main`.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Sequence

from .._namespace import public_dir
from ..body import Body
from ..errors import MISSING, InvalidInputError, SomersaultError, require
from ..planners import lower_bound, plan
from ..planners._motion import table
from .parsing import Usage
from .status import EXIT_MISSED, LANDING_RTOL, LANDING_TOLERANCE

__all__ = ["COMMANDS"]

def _make_plan(args: argparse.Namespace):
    body = Body.from_spec(args.body)
    return plan(body, args.x0, args.target, u_max=args.u_max, momentum=args.momentum,
                modulo_2pi=args.modulo_2pi, method=args.method, final_time=args.final_time)


def _print_table(rows: Sequence[tuple[str, str]]) -> None:
    print(table(rows))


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
    # Bounded at the speed asked for: a two-switch plan at a final time lowers its own.
    bound = lower_bound(the_plan, u_max=args.u_max) if args.lower_bound else None
    if bound is not None:
        summary["lower_bound"] = bound.summary()
    _warn_uncertified(the_plan)
    if args.json:
        print(json.dumps(summary))
        return _landing_status(simulation)
    rows = the_plan.rows()
    if args.final_time is not None and the_plan.u_max < args.u_max:  # the two-switch plan
        lowered = ("joint speed [rad/s]", f"{the_plan.u_max:.6f}   (lowered from u_max = "
                                          f"{args.u_max:g} to meet the final time)")
        rows = [lowered if name == lowered[0] else (name, text) for name, text in rows]
    rows.append(("final error, simulated [rad]",
                 " ".join(f"{e:.3e}" for e in simulation.final_error)))
    if bound is not None:
        rows += [("lower bound on T [s]", f"{bound.T:.6f}   (no motion to this target within "
                                          f"u_max = {bound.u_max:g} rad/s is faster; "
                                          f"{bound.cells} cells of {bound.spacing:.3g} rad)"),
                 ("T above the bound", f"{100 * bound.gap:.2f} % of T")]
    _print_table(rows)
    return _landing_status(simulation)


def _warn_uncertified(the_plan) -> None:
    check = getattr(the_plan, "pontryagin", None)
    if check is not None and not check.holds:
        failing = ", ".join(f"{name.replace('_', ' ')} {value:.1e}"
                            for name, value in check.failures.items())
        _warn(f"the time-optimal motion lands, but Pontryagin's conditions do not hold to "
              f"{check.tolerance:g} ({failing}): it is not certified time-optimal")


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
    from .. import report  # noqa: PLC0415  (imported when used)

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


def _silhouette(args: argparse.Namespace, body: Body):
    """The human silhouette that ``--human SEX`` asks for, or None (the stick figure)."""
    if args.human is None:
        return None
    from ..figures.silhouette import Silhouette  # noqa: PLC0415  (the figures extra, checked)

    return Silhouette.of(body, args.human)


def _cmd_animate(args: argparse.Namespace) -> int:
    report = _presentation("somersault animate")
    the_plan = _make_plan(args)
    _print_files(report.write_animation(the_plan, args.out, stem="animation",
                                        mp4=not args.no_mp4,
                                        silhouette=_silhouette(args, the_plan.body)), args.out)
    return 0


def _compare_shapes(args: argparse.Namespace, the_dive) -> int:
    """``somersault dive --compare-shapes``: the table (or JSON), and the figure with --out."""
    from ..dive.shapes import compare_shapes  # noqa: PLC0415  (imported when used)

    comparison = compare_shapes(the_dive)
    summary = comparison.summary()
    files = []
    if args.out is not None:
        report = _presentation("somersault dive --compare-shapes --out")
        from ..figures.bodies import plot_shapes  # noqa: PLC0415  (the figures extra, checked)

        drawn = plot_shapes(comparison, silhouette=_silhouette(args, the_dive.body))
        files = report.save_figures({"shapes": drawn}, args.out)
        summary["files"] = [str(path) for path in files]
    if args.json:
        print(json.dumps(summary))
        return 0
    print(f"{'':32s}{'Z (two-switch)':>16s}{'pike (ranges)':>16s}")
    for quantity, z, pike in comparison.rows():
        print(f"{quantity:32s}{z:>16s}{pike:>16s}")
    if files:
        print()
        _print_files(files, args.out)
    return 0


def _cmd_verify(args: argparse.Namespace) -> int:
    from ..verification import VerificationError, verify  # noqa: PLC0415  (imported when used)

    the_plan = _make_plan(args)
    settings = {"accurate": args.accurate, "gravity": args.gravity,
                "takeoff_velocity": (args.horizontal_velocity or 0.0,
                                     args.takeoff_velocity or 0.0)}
    if args.timestep is not None:
        settings["timestep"] = args.timestep
    if args.stiffness is not None:
        settings["stiffness"] = args.stiffness
    try:
        result = verify(the_plan, engine=args.engine, **settings)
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
        ("model_discrepancy [rad]", f"{result.model_discrepancy:.3e}   "
                                    "(engine - eq. 2, same joints)"),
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
    from .. import dive as dives  # noqa: PLC0415  (imported when used)

    if args.solve_for is None and args.momentum is None:
        raise Usage("the following arguments are required: --momentum")
    if args.solve_for is not None and args.method is not None:
        raise Usage("--method cannot be combined with --solve-for momentum: the least "
                     "momentum is found with the time-optimal method's trials")
    if args.human is not None and args.out is None:
        raise Usage("--human draws the body in the files --out writes (the dive's animation, "
                    "or the shapes' figure): give --out too")
    if args.compare_shapes and (args.method is not None or args.solve_for is not None):
        raise Usage("--compare-shapes plans both shapes itself: not with --method or "
                    "--solve-for")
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
    if args.compare_shapes:
        return _compare_shapes(args, the_dive)
    planned = dives.plan_dive(the_dive, method=method)
    try:  # the plan stands whether or not its range can be computed
        low, high = dives.feasible_range(the_dive, method)
        missing = None
    except SomersaultError as error:
        low = high = None
        missing = str(error)
    summary = {**planned.summary(), "feasible_range": None if missing else [low, high],
               **({"feasible_range_error": missing} if missing else {})}
    files = []
    if args.out is not None:
        report = _presentation("somersault dive --out")
        files = report.write_animation(planned.plan, args.out, stem="dive", flight=flight,
                                       title=f"{args.somersaults:g} somersaults, "
                                             f"{method}, T = {planned.plan.T:.3f} s",
                                       silhouette=_silhouette(args, planned.plan.body))
        summary["files"] = [str(path) for path in files]
    if args.json:
        print(json.dumps(summary))
        return 0
    rows = [
        *planned.rows(),
        ("feasible range [s]", f"not computed: {missing}" if missing else
         f"[{low:.6f}, {'none' if high is None else f'{high:.6f}'}]"),
        ("final error, simulated [rad]", " ".join(f"{e:.3e}" for e in planned.final_error)),
    ]
    rows += [("wrote", str(path)) for path in files]
    _print_table(rows)
    return 0


def _cmd_robustness(args: argparse.Namespace) -> int:
    from .. import robustness  # noqa: PLC0415  (imported when used)
    from .._validation import integer_option, output_folder  # noqa: PLC0415

    config = robustness.Study(
        body=Body.from_spec(args.body), momentum=args.momentum, u_max=args.u_max,
        drop=args.drop, takeoff_velocity=args.takeoff_velocity, somersaults=args.somersaults,
        takeoff_posture=tuple(args.takeoff_posture), entry_joints=tuple(args.entry_joints),
        trials=args.trials, seed=args.seed, perturbation=args.perturbation,
        reversal_time=args.reversal_time, latency=args.latency)
    if args.out is not None:  # checked before the studies, which take minutes
        report = _presentation("somersault robustness --out")
        integer_option("dpi", args.dpi, *report.DPI_RANGE)
        output_folder("out", args.out)
    require("mujoco", "mujoco", "somersault robustness")
    result = robustness.study(config, jobs=args.jobs)
    files = []
    if args.out is not None:
        files = _robustness_figures(robustness, config, result, args)
    if args.json:
        print(json.dumps({**result.summary(), **({"files": [str(f) for f in files]}
                                                 if files else {})}))
        return 0
    rows = [("flight time [s]", f"{result.flight_time:.6f}"),
            ("trials, seed", f"{config.trials}, {config.seed}"),
            ("motor torques [N m]", " ".join(f"{value:.4g}" for value in result.torques))]
    for key, name in (("open_loop", "open loop"), ("closed_loop", "closed loop")):
        loop = getattr(result, key)
        theta, joints = loop["theta_error_deg"], loop["joint_error_deg"]
        rows += [(f"{name}: landed", f"{100 * loop['success_rate']:.1f} %   (within "
                                     f"{robustness.SUCCESS_THETA:g} deg in theta, "
                                     f"{robustness.SUCCESS_JOINTS:g} deg in each joint)"),
                 (f"{name}: |theta error| [deg]", _quantiles(theta)),
                 (f"{name}: |joint error| [deg]", _quantiles(joints))]
    ticks = result.closed_loop["tick_us"]
    rows.append(("controller tick [us]", f"median {ticks['median']:.0f}, p99 {ticks['p99']:.0f}, "
                                         f"p99.9 {ticks['p999']:.0f}"))
    _print_table(rows)
    if files:
        print()
        _print_files(files, args.out)
    return 0


def _quantiles(values: dict) -> str:
    return ", ".join(f"{name} {values[name]:.3g}" for name in ("median", "p95", "p99", "max"))


def _robustness_figures(robustness, config, result, args) -> list:
    from dataclasses import replace  # noqa: PLC0415

    report = _presentation("somersault robustness --out")
    from ..figures import robustness as drawn  # noqa: PLC0415  (imported when used)

    by_size = {}
    for size in (0.05, 0.10, 0.15, 0.20):
        by_size[size] = (result if size == config.perturbation else
                         robustness.study(replace(config, perturbation=size), jobs=args.jobs))
    open_flight, closed_flight, controller = robustness.trial(config, 0, record=True)
    figures = {"landing_errors": drawn.plot_error_cdf(result),
               "success_rate": drawn.plot_success_rate(by_size),
               "one_dive": drawn.plot_closed_loop_dive(controller.plan, closed_flight,
                                                       open_flight)}
    return report.save_figures(figures, args.out, dpi=args.dpi)


def _cmd_body(args: argparse.Namespace) -> int:
    from .._output import write_text_atomically  # noqa: PLC0415
    from ..body import FIELDS  # noqa: PLC0415

    if args.height is not None:
        missing = [f"--{name}" for name in ("mass", "sex") if getattr(args, name) is None]
        if missing:
            raise InvalidInputError(missing[0].lstrip("-"), MISSING,
                                    f"is needed with --height ({' and '.join(missing)} missing)")
        body = Body.human(height=args.height, mass=args.mass, sex=args.sex)
    elif args.mass is not None or args.sex is not None:
        raise InvalidInputError("mass" if args.mass is not None else "sex",
                                args.mass if args.mass is not None else args.sex,
                                "is only used with --height")
    else:
        body = (Body.from_yeadon(args.yeadon) if args.yeadon is not None
                else Body.from_spec(args.body or "nam2003"))
    smallest, largest = body.inertia_range
    written = None
    if args.toml is not None:
        written = write_text_atomically(args.toml, body.to_toml())
    if args.json:
        print(json.dumps({**{name: getattr(body, name) for name in FIELDS},
                          "psi1_range": body.psi1_range, "psi2_range": body.psi2_range,
                          "total_mass": body.total_mass,
                          "inertia_range": [smallest, largest],
                          **({"toml": str(written)} if written else {})}))
        return 0
    units = {"M": "kg", "m1": "kg", "m2": "kg", "J": "kg m^2", "J1": "kg m^2", "J2": "kg m^2"}
    rows = [(f"{name} [{units.get(name, 'm')}]", f"{getattr(body, name):.6g}") for name in FIELDS]
    rows.append(("total mass [kg]", f"{body.total_mass:.6g}"))
    rows.append(("inertia about the CG [kg m^2]", f"{smallest:.6g} to {largest:.6g}"))
    for name in ("psi1_range", "psi2_range"):
        value = getattr(body, name)
        rows.append((f"{name} [rad]", "none" if value is None else
                     f"{value[0]:.6g} to {value[1]:.6g}"))
    _print_table(rows)
    if written:
        print(f"wrote {Path(written).resolve()}")
    return 0


#: The function that runs each command, by name.
COMMANDS = {"plan": _cmd_plan, "verify": _cmd_verify, "dive": _cmd_dive,
            "robustness": _cmd_robustness, "body": _cmd_body,
            "reproduce": _cmd_reproduce, "plot": _cmd_plot, "animate": _cmd_animate}

__dir__ = public_dir(__all__)
