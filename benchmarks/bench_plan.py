"""How long one call of ``somersault.plan`` takes for the paper's example.

Beside it, in the same run, the same plan computed the textbook way: q3(t1)
with ``scipy.integrate.quad`` and η(t2) with ``scipy.optimize.brentq`` on
eq. (34), with the same closed-form h1, h2. Prints medians over repeated
batches and the ratio; rerun with ``make benchmark`` or
``.venv/bin/python benchmarks/bench_plan.py``.
"""

from __future__ import annotations

import math
import platform
import statistics
import sys
import time
from datetime import date

import numpy as np
from scipy.integrate import quad
from scipy.optimize import brentq

import somersault
from somersault.dynamics import body_rate
from somersault.paper import EXAMPLE
from somersault.reduced import ReducedSystem

BATCH = 200
REPEATS = 60


def quad_brentq_plan(body, x0, target, u_max, momentum):
    """The example's "-+" plan with adaptive quadrature and root finding (the baseline)."""
    q1, q2, q3 = (x0[i] - target[i] for i in range(3))
    direction = math.copysign(1.0, q2 - q1)
    t1 = abs(q2 - q1) / (2 * u_max)
    u = np.array([direction * u_max, -direction * u_max])

    def rate(t):
        return float(body_rate(body, np.array([x0[0] + u[0] * t, x0[1] + u[1] * t, 0.0]), u,
                               momentum))

    q3_t1 = q3 + quad(rate, 0.0, t1, epsabs=1e-13, epsrel=1e-13)[0]
    eta1 = 0.5 * (q1 + q2)
    reduced = ReducedSystem.for_target(body, target[:2], momentum, u_max)
    R = float(reduced.h1(eta1)) - q3_t1
    bound = min(eta1, 0.0)
    eta2 = brentq(lambda eta: float(reduced.h1(eta) - reduced.h2(eta)) - R,
                  bound - 4 * math.pi, bound, xtol=1e-14)
    t2 = t1 + (eta1 - eta2) / u_max
    return t1, t2, t2 - eta2 / u_max


def median_seconds(function) -> float:
    samples = []
    for _ in range(REPEATS):
        start = time.perf_counter()
        for _ in range(BATCH):
            function()
        samples.append((time.perf_counter() - start) / BATCH)
    return statistics.median(samples)


def main() -> None:
    body = EXAMPLE.body()
    args = (body, EXAMPLE.x0, EXAMPLE.target)
    kwargs = dict(u_max=EXAMPLE.u_max, momentum=EXAMPLE.momentum)

    ours = somersault.plan(*args, **kwargs)
    baseline = quad_brentq_plan(*args, EXAMPLE.u_max, EXAMPLE.momentum)
    agreement = max(abs(a - b) for a, b in zip((ours.t1, ours.t2, ours.T), baseline))

    # Interleave the two so that drifts of the machine hit both alike.
    plan_times, baseline_times = [], []
    for _ in range(3):
        plan_times.append(median_seconds(lambda: somersault.plan(*args, **kwargs)))
        baseline_times.append(median_seconds(
            lambda: quad_brentq_plan(*args, EXAMPLE.u_max, EXAMPLE.momentum)))
    plan_median = statistics.median(plan_times)
    baseline_median = statistics.median(baseline_times)

    print(f"date: {date.today()}  python: {sys.version.split()[0]}  numpy: {np.__version__}  "
          f"machine: {platform.machine()} {platform.processor() or ''}".rstrip())
    print(f"somersault.plan (closed form + Gauss-Legendre): median {plan_median * 1e6:8.1f} us")
    print(f"quad + brentq baseline (same plan):             median {baseline_median * 1e6:8.1f} us")
    print(f"ratio baseline / plan: {baseline_median / plan_median:.1f}")
    print(f"largest difference of t1, t2, T between the two: {agreement:.2e} s")


if __name__ == "__main__":
    main()
