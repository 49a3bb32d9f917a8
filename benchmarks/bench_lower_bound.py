"""The proven lower bound on the minimum time against the time-optimal method's T.

On the peer benchmark's 30 cases (``bench_time_optimal_peer.cases``: random bodies, both
signs of P0, two-switch T from 0.4 to 8 s) and the paper's dive, per case: the method's T
(``somersault.plan(..., method="time-optimal")``), the bound of
``somersault.lower_bound`` on its request with the default grid, their gap
(T − bound) / T, the grid's spacing and cells, and the bound's time. The bracket
[bound, T] holds the global optimum whichever basin the method found.

With ``--layers K`` the bound's W is piecewise linear in θ too (``lower_bound(...,
layers=K)``); ``--cases 0`` runs the paper's dive alone.

Rerun: .venv/bin/python benchmarks/bench_lower_bound.py [--cases N] [--spacing H] [--layers K]
"""

from __future__ import annotations

import argparse
import math
import statistics
import time
from datetime import date

import somersault
from bench_time_optimal_peer import cases


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", type=int, default=None, help="only the first N peer cases")
    parser.add_argument("--spacing", type=float, default=somersault.planners.bounds.SPACING)
    parser.add_argument("--layers", type=int, default=0)
    args = parser.parse_args()
    rows = [("paper's dive", somersault.Body.nam2003(), (-0.5, 0.0, -math.pi / 2),
             (0.0, 0.0, 2.5 * math.pi), 4.0, 70.0)]
    for name, body, x0, target, u_max, momentum, two_switch in cases():
        rows.append((f"{name}, two-switch T {two_switch:.2f} s", body, x0, target, u_max,
                     momentum))
    if args.cases is not None:
        rows = rows[:args.cases + 1]
    print(f"# {date.today()}: lower bound (spacing {args.spacing} rad, {args.layers} layers) "
          f"against the method's T")
    print("| case | T [s] | bound [s] | gap | cells x spacing [rad] | bound time [s] |")
    print("|---|---|---|---|---|---|")
    gaps, times = [], []
    for name, body, x0, target, u_max, momentum in rows:
        plan = somersault.plan(body, x0, target, u_max=u_max, momentum=momentum,
                               method="time-optimal")
        start = time.perf_counter()
        bound = somersault.lower_bound(plan, spacing=args.spacing, layers=args.layers)
        elapsed = time.perf_counter() - start
        gaps.append(bound.gap)
        times.append(elapsed)
        print(f"| {name} | {plan.T:.6f} | {bound.T:.6f} | {100 * bound.gap:.2f} % "
              f"| {bound.cells} x {bound.spacing:.3f} | {elapsed:.2f} |", flush=True)
    print(f"\ngap: median {100 * statistics.median(gaps):.2f} %, largest {100 * max(gaps):.2f} %; "
          f"bound time: median {statistics.median(times):.2f} s, largest {max(times):.2f} s")


if __name__ == "__main__":
    main()
