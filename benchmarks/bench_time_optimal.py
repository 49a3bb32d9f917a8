"""Time-optimal motions against the paper's two-switch plan, and against a fine transcription.

For the paper's example and 20 further dives (1 to 3 somersaults, varied bodies, postures,
momenta of both signs and speed bounds):

* T of the two-switch plan and T* of the time-optimal method, and their ratio;
* the method's solve time (``somersault.plan(..., method="time-optimal")``: a multi-start
  transcription on 8 intervals (two RK4 steps each, fatrop), a warm-started one on >= 120
  (one RK4 step each, IPOPT with stage-wise derivatives), the exact refinement and the
  simulation check; the Pontryagin check, computed when first asked for, is not included);
  the basin search's NLP serves every body and is built once per process, by a first call
  before the table (the paper's dive with a body 10 % heavier, timed and printed on its
  own: it also loads the solvers, which the table's first case would otherwise pay for
  alone; each case still builds its own body's NLPs);
* the reference: a direct transcription on 400 intervals (one RK4 step each) from the same
  seven initial guesses, its T and its solve time, measured in the same run: the textbook
  NLP (``standard_nlp.transcribe_standard``: CasADi's automatic derivatives, IPOPT), the
  speed goals' baseline; and, to show what the method gains beyond a faster transcription,
  the same 400 intervals with the method's own ``transcribe`` (IPOPT with stage-wise
  derivatives, the same iterates to rounding).

Every time is the median of three rounds per case; each round runs the method and then
both references, so the three see the machine in the same state, and each run builds its
NLPs again (the per-body caches and the references' NLPs are cleared before it).

Rerun: .venv/bin/python benchmarks/bench_time_optimal.py
"""

from __future__ import annotations

import dataclasses
import math
import statistics
import time
from datetime import date

import numpy as np

import somersault
from somersault.errors import UnreachableTargetError
from somersault.paper import EXAMPLE
from somersault.planners.time_optimal import transcribe
from somersault.planners.time_optimal.transcription import _stagewise_solver
from standard_nlp import forget_bodies, transcribe_standard

REFERENCE_INTERVALS = 400
REPEATS = 3
"""Rounds per case, each timing the method and both references; the table gives medians."""


def cases(count: int = 20, seed: int = 7):
    """(name, body, x0, target, u_max, momentum): the paper's example and ``count`` dives."""
    yield "paper example", EXAMPLE.body(), EXAMPLE.x0, EXAMPLE.target, EXAMPLE.u_max, 70.0
    rng = np.random.default_rng(seed)
    somersaults = (1.0, 1.5, 2.0, 2.5, 3.0)
    for index in range(count):
        body = somersault.Body(
            M=rng.uniform(30, 70), m1=rng.uniform(4, 12), m2=rng.uniform(8, 22),
            l1=rng.uniform(0.4, 0.7), l2=rng.uniform(0.5, 0.95), r=rng.uniform(0.1, 0.25),
            J=rng.uniform(0.8, 2.5), J1=rng.choice([0.0, rng.uniform(0.0, 0.2)]),
            J2=rng.choice([0.0, rng.uniform(0.0, 0.4)]))
        turns = somersaults[index % len(somersaults)]
        sign = 1.0 if index % 3 else -1.0
        momentum = sign * rng.uniform(50.0, 80.0) * turns
        theta0 = rng.uniform(-math.pi, math.pi)
        x0 = (rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0), theta0)
        target = (rng.uniform(-0.4, 0.4), rng.uniform(-0.4, 0.4),
                  theta0 + sign * 2.0 * math.pi * turns)
        yield (f"{turns:g} somersaults, P0 {momentum:+.0f}", body, x0, target,
               rng.uniform(4.0, 8.0), momentum)


def main() -> None:
    print(f"date: {date.today()}")
    # A body of its own: the table's cases then each build their body's NLPs, as before.
    warm_up = dataclasses.replace(EXAMPLE.body(), M=1.1 * EXAMPLE.body().M)
    start = time.perf_counter()
    somersault.plan(warm_up, EXAMPLE.x0, EXAMPLE.target, u_max=EXAMPLE.u_max,
                    momentum=EXAMPLE.momentum, method="time-optimal")
    print(f"first call in this process (the paper's dive with a body 10 % heavier: loads "
          f"the solvers, builds the shared basin-search NLP): {time.perf_counter() - start:.2f} s")
    rows, ratios, speedups, speedups_structured, references_disagree = [], [], [], [], []
    method_spread, reference_spread, reference_structured_spread = [], [], []
    header = ("| case | T two-switch [s] | T* [s] | T*/T | T reference N=400 [s] | "
              "|T*-T_ref|/T_ref | method [s] | reference, standard [s] | speed-up | "
              "reference, structured [s] | speed-up | singular arcs | Pontryagin | "
              "final error [rad] |")
    print(header)
    print("|" + "---|" * 14)
    for name, body, x0, target, u_max, momentum in cases():
        try:
            two_switch = somersault.plan(body, x0, target, u_max=u_max, momentum=momentum).T
        except UnreachableTargetError:
            two_switch = math.nan
        # Each round times the method and both references in turn, so all three see
        # the machine in the same state; each builds its NLPs again (the caches
        # cleared), and the table gives the medians of the rounds.
        method_times, reference_times, reference_structured_times = [], [], []
        for _ in range(REPEATS):
            forget_bodies()  # each repeat builds its body's NLPs, as a new body does
            start = time.perf_counter()
            fastest = somersault.plan(body, x0, target, u_max=u_max, momentum=momentum,
                                      method="time-optimal")
            method_times.append(time.perf_counter() - start)
            start = time.perf_counter()  # transcribe_standard builds its NLP anew
            reference = transcribe_standard(body, x0, target, u_max=u_max, momentum=momentum,
                                            intervals=REFERENCE_INTERVALS, substeps=1)
            reference_times.append(time.perf_counter() - start)
            _stagewise_solver.cache_clear()
            start = time.perf_counter()
            reference_structured = transcribe(body, x0, target, u_max=u_max,
                                              momentum=momentum,
                                              intervals=REFERENCE_INTERVALS, substeps=1)
            reference_structured_times.append(time.perf_counter() - start)
        method_time = statistics.median(method_times)
        reference_time = statistics.median(reference_times)
        reference_structured_time = statistics.median(reference_structured_times)
        for times, spread in ((method_times, method_spread),
                              (reference_times, reference_spread),
                              (reference_structured_times, reference_structured_spread)):
            spread.append((max(times) - min(times)) / statistics.median(times))
        references_disagree.append(abs(reference_structured.T - reference.T) / reference.T)
        error = float(np.max(np.abs(
            somersault.simulate(body, x0, fastest, momentum=momentum).final_error)))
        agreement = abs(fastest.T - reference.T) / reference.T
        ratio = fastest.T / two_switch
        speedup = reference_time / method_time
        ratios.append(ratio)
        speedups.append(speedup)
        speedups_structured.append(reference_structured_time / method_time)
        rows.append((agreement, fastest.T <= two_switch or math.isnan(two_switch), error,
                     method_time))
        print(f"| {name} | {two_switch:.4f} | {fastest.T:.5f} | {ratio:.3f} | {reference.T:.5f} | "
              f"{agreement:.1e} | {method_time:.2f} | {reference_time:.2f} | {speedup:.1f} | "
              f"{reference_structured_time:.2f} | {speedups_structured[-1]:.1f} | "
              f"{fastest.singular_arcs} | {'holds' if fastest.pontryagin.holds else 'fails'} | "
              f"{error:.0e} |", flush=True)
    print()
    print(f"T*/T: median {statistics.median(ratios):.3f}, range {min(ratios):.3f} .. "
          f"{max(ratios):.3f}")
    print(f"largest |T* - T_ref| / T_ref: {max(r[0] for r in rows):.1e}")
    print(f"T* <= two-switch T on every case: {all(r[1] for r in rows)}")
    print(f"largest simulated final error: {max(r[2] for r in rows):.1e} rad")
    print(f"method solve time: median {statistics.median(r[3] for r in rows):.2f} s, "
          f"largest {max(r[3] for r in rows):.2f} s")
    print(f"speed-up over the standard reference: median {statistics.median(speedups):.1f}, "
          f"range {min(speedups):.1f} .. {max(speedups):.1f}")
    print(f"speed-up over the structured reference: median "
          f"{statistics.median(speedups_structured):.1f}, range {min(speedups_structured):.1f} .. "
          f"{max(speedups_structured):.1f}")
    for label, values in (("standard", speedups), ("structured", speedups_structured)):
        print(f"cases at least 10 x faster than the reference ({label}): "
              f"{sum(v >= 10.0 for v in values)} of {len(values)}")
    print(f"cases above 1 s: {sum(r[3] > 1.0 for r in rows)} of {len(rows)}")
    for label, spread in (("method", method_spread), ("standard reference", reference_spread),
                          ("structured reference", reference_structured_spread)):
        print(f"largest spread of a case's {REPEATS} runs of the {label} "
              f"((max - min) / median): {max(spread):.2f}")
    print(f"the two references' T agree to {max(references_disagree):.1e} (relative)")
    print(f"method solve time, all {len(rows)} cases: {sum(r[3] for r in rows):.2f} s")


if __name__ == "__main__":
    main()
