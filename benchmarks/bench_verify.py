"""The MuJoCo check of the paper's example: accuracy and time, and how the drive's error shrinks.

Rerun: .venv/bin/python benchmarks/bench_verify.py
Baseline in the same run: the plan's own DOP853 simulation (somersault.simulate).
"""

from __future__ import annotations

import statistics
import time
from datetime import date

import somersault
from somersault.paper import EXAMPLE


def timed(function, repeats: int = 5):
    samples, result = [], None
    for _ in range(repeats):
        start = time.perf_counter()
        result = function()
        samples.append(time.perf_counter() - start)
    return statistics.median(samples), result


def main() -> None:
    plan = EXAMPLE.plan()
    body = plan.body
    simulate_time, _ = timed(lambda: somersault.simulate(body, plan.x0, plan, momentum=70.0))
    print(f"date: {date.today()}  mujoco {__import__('mujoco').__version__}")
    print(f"simulate (DOP853, baseline): median {simulate_time:.3f} s")
    print("| setting | timestep [s] | stiffness [rad/s] | theta_error [rad] | momentum drift "
          "| model discrepancy [rad] | joint tracking [rad] | verify median [s] | ratio to simulate |")
    print("|---|---|---|---|---|---|---|---|---|")
    rows = [("default", {}), ("accurate", {"accurate": True})]
    rows += [(f"h = {h:g}, omega = {w:g}", {"timestep": h, "stiffness": w})
             for h, w in ((1e-3, 100.0), (1e-3, 200.0), (1e-3, 800.0), (5e-4, 400.0))]
    for name, settings in rows:
        seconds, result = timed(lambda: somersault.verify(body, plan, **settings))
        print(f"| {name} | {result.settings['timestep']:g} | {result.settings['stiffness']:g} | "
              f"{result.theta_error:.2e} | {result.momentum_drift:.1e} | "
              f"{result.model_discrepancy:.1e} | {result.joint_tracking_error:.1e} | "
              f"{seconds:.3f} | {seconds / simulate_time:.1f} |")


if __name__ == "__main__":
    main()
