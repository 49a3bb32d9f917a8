"""The time-optimal method on the paper's dive across speed bounds, 1 to 100 rad/s.

Every bound is planned as the same problem at the method's working speed
(4 rad/s, P0 scaled alike): the table shows T, how the singular arcs were
refined, the Pontryagin check and the wall time of one plan per bound (a
fresh process, the per-body caches of earlier bounds kept). No goal is set
on it; it shows where the one working speed's grids serve a bound less well.

Rerun: .venv/bin/python benchmarks/bench_time_optimal_bounds.py
"""

from __future__ import annotations

import time
from datetime import date

import numpy as np

import somersault
from somersault.paper import EXAMPLE

BOUNDS = (1.0, 2.0, 4.0, 8.0, 9.0, 10.0, 12.0, 14.0, 16.0, 20.0, 100.0)


def main() -> None:
    body = somersault.Body.nam2003()
    print(f"date: {date.today().isoformat()}")
    print("| u_max [rad/s] | T [s] | singular arcs | Pontryagin | final error [rad] "
          "| wall time [s] |")
    print("|---|---|---|---|---|---|")
    for u_max in BOUNDS:
        start = time.perf_counter()
        fastest = somersault.plan(body, EXAMPLE.x0, EXAMPLE.target, u_max=u_max, momentum=70.0,
                                  method="time-optimal")
        elapsed = time.perf_counter() - start
        check = fastest.pontryagin
        verdict = "holds" if check.holds else "fails (" + ", ".join(
            f"{name} {value:.1e}" for name, value in check.failures.items()) + ")"
        print(f"| {u_max:g} | {fastest.T:.6f} | {fastest.singular_arcs} | {verdict} | "
              f"{np.max(np.abs(fastest.final_error)):.0e} | {elapsed:.1f} |", flush=True)


if __name__ == "__main__":
    main()
