"""Planning a dive for its flight time: the two-switch plan at reduced speed against min-effort.

For the paper's body and dive (1.5 somersaults, P0 = 70 kg·m²/s, u_max = 4 rad/s) and flights
off a 10 m platform at takeoff velocities that give flight times inside the two-switch range,
one call of ``somersault.plan(..., final_time=T_f)`` with ``bang-bang`` (joint speed found by
root finding, every trial in closed form) and with ``min-effort`` (CasADi), in the same run.

Rerun: .venv/bin/python benchmarks/bench_dive.py
"""

from __future__ import annotations

import statistics
import time
from datetime import date

import numpy as np

import somersault
from somersault.dive import Dive, Flight


def median_seconds(function, repeats: int) -> float:
    samples = []
    for _ in range(repeats):
        start = time.perf_counter()
        function()
        samples.append(time.perf_counter() - start)
    return statistics.median(samples)


def main() -> None:
    body = somersault.Body.nam2003()
    print(f"date: {date.today()}")
    print("| takeoff velocity [m/s] | flight time [s] | reduced speed [rad/s] | bang-bang median "
          "[ms] | min-effort median [ms] | ratio | final errors (bang-bang, min-effort) [rad] |")
    print("|---|---|---|---|---|---|---|")
    fast, slow = [], []
    for v0 in np.linspace(4.8, 9.5, 8):
        dive = Dive(body, 70.0, 4.0, Flight(takeoff_velocity=float(v0), drop=10.0))
        args = (body, dive.takeoff_posture, dive.target)
        kwargs = dict(u_max=4.0, momentum=70.0, final_time=dive.flight_time)
        two_switch = somersault.plan(*args, **kwargs)
        effortless = somersault.plan(*args, **kwargs, method="min-effort")
        t_fast = median_seconds(lambda: somersault.plan(*args, **kwargs), 200)
        t_slow = median_seconds(lambda: somersault.plan(*args, **kwargs, method="min-effort"), 5)
        errors = [float(np.max(np.abs(somersault.simulate(body, dive.takeoff_posture, p,
                                                          momentum=70.0).final_error)))
                  for p in (two_switch, effortless)]
        fast.append(t_fast)
        slow.append(t_slow)
        print(f"| {v0:.2f} | {dive.flight_time:.4f} | {two_switch.u_max:.4f} | {t_fast * 1e3:.2f} | "
              f"{t_slow * 1e3:.0f} | {t_slow / t_fast:.0f} | {errors[0]:.0e}, {errors[1]:.0e} |",
              flush=True)
    print(f"\nbang-bang at the flight time: median {statistics.median(fast) * 1e3:.2f} ms, "
          f"largest {max(fast) * 1e3:.2f} ms; min-effort median {statistics.median(slow):.2f} s")


if __name__ == "__main__":
    main()
