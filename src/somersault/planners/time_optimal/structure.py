"""Planners layer, time-optimal step 2: the switching structure of a transcription; its repairs."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from ..._namespace import public_dir
from .transcription import Transcription

__all__ = ["detect_structure", "structure_of", "merged", "structure_text",
           "rest_entered_singular", "with_singular_arcs", "with_arcs_of_the_other_bound",
           "COLLAPSED", "INSERTED"]


BLIP = 0.5
"""Of u_max: a short run dipping further than this between equal bang values is an arc."""

HELD_AT = {"<": ("-", "+"), ">": ("+", "-")}
"""Per held kind, the bang kinds that reach the limit and that leave it."""

END_AT_LIMIT = 4 * np.finfo(float).eps
"""Relative: how close to a limit the start (or the target) must be to begin (end) held there."""

AT_LIMIT = 1e-5
"""rad: how close to a limit a transcription's joint must be at both ends of an interval
to be read as held there.

An interior-point solver keeps a bound a little inside: a joint resting at
its limit sits 1e-8 to 1e-6 rad from it, creeping, on the grids here. A joint
that only passes the limit moves about u_max × the interval (several
hundredths of a radian) across an interval, so it is never within this at both ends."""


def _mean(values: NDArray, edges: NDArray, first: int, last: int) -> float:
    """The time-weighted mean rate over intervals ``first`` to ``last - 1``."""
    widths = np.diff(edges[first:last + 1])
    return float(np.dot(values[first:last], widths) / widths.sum())


def _joint_runs(values: NDArray, edges: NDArray, u_max: float, tolerance: float,
                angles: NDArray | None = None, limits=(-np.inf, np.inf)):
    """Per joint: runs (kind, t_start, t_end) with kind "+", "-", "S", "0", "<" or ">".

    ``values`` (N,) are one joint's rates on the intervals between ``edges``
    (N + 1,); ``angles`` (N + 1,) its angles at the edges and ``limits`` its
    range: an interval that begins and ends at a limit (within
    :data:`AT_LIMIT` rad) is held there, ``"<"`` at the lower, ``">"`` at the upper.
    """
    labels = np.where(values >= u_max * (1 - tolerance), "+",
                      np.where(values <= -u_max * (1 - tolerance), "-", "i"))
    if angles is not None:
        for kind, limit in zip("<>", limits):
            if not np.isfinite(limit):  # no range on that side
                continue
            at = np.abs(angles - limit) <= AT_LIMIT
            # The first and last nodes are the start and the target, exactly: a
            # joint there only near its limit moves to it (or from it) first.
            at[[0, -1]] = np.abs(angles[[0, -1]] - limit) <= END_AT_LIMIT * max(1.0, abs(limit))
            labels = np.where(at[:-1] & at[1:], kind, labels)
    runs = []  # (label, first interval, one past the last)
    start = 0
    for i in range(1, len(labels) + 1):
        if i == len(labels) or labels[i] != labels[start]:
            runs.append([labels[start], start, i])
            start = i
    arcs: list[list] = []  # [kind, t_start, t_end]
    for index, (label, first, last) in enumerate(runs):
        if label != "i":
            arcs.append([label, edges[first], edges[last]])
            continue
        if last - first > 3 and edges[last] - edges[first] > 0.01 * edges[-1]:  # singular
            # Split into moving (S) and resting (0) parts: a joint may slow down
            # along its singular curve and then hold a posture.
            still = np.abs(values[first:last]) < 0.02 * u_max
            piece = first
            for i in range(first + 1, last + 1):
                if i == last or still[i - first] != still[piece - first]:
                    arcs.append(["0" if still[piece - first] and i - piece > 1 else "S",
                                 edges[piece], edges[i]])
                    piece = i
            continue
        # A switch inside a short run of interior values: place it where the
        # run's mean rate puts it, between the neighbouring bang values.
        before = runs[index - 1][0] if index > 0 else None
        after = runs[index + 1][0] if index + 1 < len(runs) else None
        t0, t1 = edges[first], edges[last]
        mean = _mean(values, edges, first, last)
        u_b = u_max if before == "+" else -u_max
        if before in ("+", "-") and after in ("+", "-") and before != after:
            switch = t0 + (t1 - t0) * (mean + u_b) / (2.0 * u_b)
            arcs[-1][2] = switch
            arcs.append([after, switch, t1])
        elif before in ("+", "-") and before == after and abs(mean - u_b) > BLIP * u_max:
            # A deep dip between equal bang values: a short arc of the other
            # sign (two switches inside the run), centred, as long as the dip.
            width = (t1 - t0) * (u_b - mean) / (2.0 * u_b)
            middle = 0.5 * (t0 + t1)
            arcs[-1][2] = middle - 0.5 * width
            arcs.append(["-" if before == "+" else "+", middle - 0.5 * width, middle + 0.5 * width])
            arcs.append([before, middle + 0.5 * width, t1])
        elif after in HELD_AT and before not in HELD_AT:
            # Reaching a limit inside the run: at the bound's rate, toward it.
            arcs.append([HELD_AT[after][0], t0, t1])
        elif before in HELD_AT and after not in HELD_AT:
            arcs.append([HELD_AT[before][1], t0, t1])  # leaving it, away from it
        elif arcs:
            arcs[-1][2] = t1  # a blip: the neighbour goes on
        else:
            arcs.append([after if after in ("+", "-") else "S", t0, t1])
    merged: list[list] = []
    for arc in arcs:
        if merged and merged[-1][0] == arc[0]:
            merged[-1][2] = arc[2]
        else:
            merged.append(arc)
    return [(str(kind), float(a), float(b)) for kind, a, b in merged]


def detect_structure(transcription: Transcription, u_max: float, *, ranges=None,
                     tolerance: float = 1e-3):
    """The switching structure of a transcription: global arcs with a kind per joint.

    Parameters
    ----------
    ranges : ((float, float), (float, float)), optional
        The joints' ranges (rad, as :attr:`~somersault.Body.joint_ranges`):
        where a joint rests at a limit its kind is ``"<"`` or ``">"``.

    Returns
    -------
    list of ((str, str), float)
        ((kind of joint 1, kind of joint 2), duration guess in s), kinds ``"+"``,
        ``"-"``, ``"S"`` (singular), ``"<"`` and ``">"`` (held at its lower or
        upper limit) or ``("0", "0")`` (both joints at rest, at a stationary
        point of the drift γ1: the doubly singular arc of a tuck held).
    """
    edges = np.linspace(0.0, transcription.T, transcription.intervals + 1)
    return structure_of(edges, transcription.u, u_max, tolerance=tolerance,
                        angles=None if ranges is None else transcription.x[:, :2], ranges=ranges)


def structure_of(edges: NDArray, u: NDArray, u_max: float, *, tolerance: float = 1e-3,
                 angles: NDArray | None = None, ranges=None):
    """The switching structure of piecewise constant rates ``u`` (N, 2) on ``edges`` (N + 1,).

    ``angles`` (N + 1, 2), the joint angles at the edges, with ``ranges``.
    See :func:`detect_structure`.
    """
    per_joint = [_joint_runs(u[:, j], edges, u_max, tolerance,
                             None if angles is None else angles[:, j],
                             (-np.inf, np.inf) if ranges is None else ranges[j])
                 for j in (0, 1)]
    times = sorted({float(edges[0]), float(edges[-1]),
                    *(run[1] for runs in per_joint for run in runs)})
    structure = []
    for a, b in zip(times[:-1], times[1:]):
        if b - a <= 1e-12:
            continue
        middle = 0.5 * (a + b)
        kinds = tuple(next(run[0] for run in runs if run[1] <= middle <= run[2])
                      for runs in per_joint)
        # Both joints still: a rest at a stationary point of the drift γ1. One
        # joint still beside a bang or singular one: an ordinary singular arc.
        if kinds != ("0", "0"):
            kinds = tuple("S" if kind == "0" else kind for kind in kinds)
        structure.append([kinds, b - a])
    shortest = 3.5 * float(np.median(np.diff(edges)))  # up to three intervals
    return merged(_without_singular_fragments(merged(structure), shortest))


def rest_entered_singular(structure, transcription: Transcription, u_max: float, *,
                          tolerance: float = 1e-3):
    """The structure with a singular arc before each rest the grid enters one joint first.

    A rest (both joints still, at a stationary point of γ1) entered from a bang
    arc is reached with both joints at their bounds up to the last moment.
    When the grid shows one joint leaving its bound before the other, the
    answer may enter the rest along that joint's singular curve (at γ's
    symmetric postures, where rests are found, ∇γ1 and the curl both vanish,
    so the rest point lies on every singular curve), on an arc shorter than
    the few intervals :func:`structure_of` absorbs into a neighbour (two
    intervals of the grid, say). Such an arc is inserted, its initial duration the
    time from the first joint leaving its bound to the rest.

    Returns
    -------
    list of ((str, str), float) or None
        The structure with the arcs inserted, or None if no rest is entered
        from a bang arc one joint first.
    """
    edges = np.linspace(0.0, transcription.T, transcription.intervals + 1)
    width = transcription.T / transcription.intervals
    out, t = [], 0.0
    for index, (kinds, duration) in enumerate(structure):
        following = structure[index + 1][0] if index + 1 < len(structure) else None
        t_end = t + duration
        if following == ("0", "0") and all(k in "+-" for k in kinds) and duration > 2 * width:
            # When each joint leaves its bound: the end of its last run of
            # bound values that reaches into the arc's last interval, or, if
            # that interval is off the bound, of the last run before it.
            leaves = []
            last = min(int((t_end - 0.5 * width) / width), transcription.intervals - 1)
            for j in (0, 1):
                bound = u_max if kinds[j] == "+" else -u_max
                at = np.abs(transcription.u[:, j] - bound) <= tolerance * u_max
                i = last
                if at[i]:
                    while i < transcription.intervals and at[i]:
                        i += 1
                else:
                    while i > 0 and not at[i - 1]:
                        i -= 1
                leaves.append(float(edges[i]))
            first = int(np.argmin(leaves))
            lead = min(t_end - leaves[first], duration - width)
            if leaves[1 - first] - leaves[first] >= 0.5 * width and lead > 0.0:
                entering = tuple("S" if j == first else kinds[j] for j in (0, 1))
                out += [(kinds, duration - lead), (entering, lead)]
                t = t_end
                continue
        out.append((kinds, duration))
        t = t_end
    return out if len(out) > len(structure) else None


def merged(structure):
    out = []
    for kinds, duration in structure:
        if out and out[-1][0] == kinds:
            out[-1][1] += duration
        else:
            out.append([kinds, duration])
    return out


def _without_singular_fragments(structure, shortest: float):
    """Absorb singular arcs shorter than ``shortest`` into a neighbour.

    They are where the grid smears a switch next to a singular arc (a joint
    reaching its rest a few intervals before the other, say); as arcs of their
    own they would impose a spurious entry condition. The neighbour chosen is
    the one whose kinds differ from the fragment's in fewer joints (then the
    longer one).
    """
    structure = [list(arc) for arc in structure]
    while True:
        fragments = [i for i, (kinds, duration) in enumerate(structure)
                     if duration < shortest and any(k in "S0" for k in kinds)
                     and len(structure) > 1]
        if not fragments:
            return [(tuple(kinds), duration) for kinds, duration in merged(structure)]
        i = min(fragments, key=lambda i: structure[i][1])
        kinds = structure[i][0]
        neighbours = [j for j in (i - 1, i + 1) if 0 <= j < len(structure)]
        j = min(neighbours, key=lambda j: (sum(a != b for a, b in zip(structure[j][0], kinds)),
                                           -structure[j][1]))
        structure[j][1] += structure[i][1]
        del structure[i]
        structure = merged(structure)


INSERTED = 1e-4
"""s: the initial length of an inserted arc of the other bound, and the least of an inserted
singular arc (the refinement sets both).

The time-optimal method inserts in its working problem (4 rad/s), where an
arc of 1e-4 s moves a joint by 4e-4 rad: a start close to the structure it
repairs, yet far from the duration bound 0."""

COLLAPSED = 1e-8
"""Relative to T: an arc the refinement shrank to this length or less is dropped before a repair
and after one.

IPOPT keeps a duration at its bound 0 about 1e-11 of T inside it. Such an
arc is no part of the motion, but its conditions remain: a collapsed
singular arc still holds its point on the curve g = 0, which the motion's
optimum need not meet, and the Pontryagin check then counts it as two switches."""


def _arc_at(edges, t: float) -> int:
    """The index of the arc that holds time ``t`` (s); the last arc's end is its own."""
    return min(int(np.searchsorted(edges, t, side="right")) - 1, len(edges) - 2)


def with_singular_arcs(kinds, durations, places):
    """A refined structure repaired: collapsed arcs dropped, singular arcs inserted.

    ``kinds`` and ``durations`` (s) are the refinement's arcs. Arcs of at
    most :data:`COLLAPSED` of T are dropped (and their neighbours
    merged where they match). ``places`` are where the Pontryagin check's
    :attr:`~.pontryagin.PontryaginCheck.sign_violations` lie, (t in s,
    joint). A violation of joint j on a bang arc next to a switch of joint j
    between its two bounds, with the other joint on the same bound on both
    sides, asks for a singular arc of joint j at that switch (the nearer one
    if the arc has two). Its initial length is the sum of the
    distances from the switch to the worst samples on either side (twice the
    one if only one side fails): the wrong-signed stretch the arc replaces.
    It is taken half from each neighbour, at most a quarter of either.

    Returns
    -------
    (list of ((str, str), float), int, int) or None
        The structure, the number of singular arcs inserted and of arcs
        dropped; None if there is nothing to drop and no violation lies next
        to such a switch.
    """
    total = float(np.sum(durations))
    kept = [[kind, float(duration)] for kind, duration in zip(kinds, durations)
            if duration > COLLAPSED * total]
    dropped = len(kinds) - len(kept)
    kept = merged(kept)
    kinds = [kind for kind, _ in kept]
    durations = np.array([duration for _, duration in kept])
    edges = np.concatenate([[0.0], np.cumsum(durations)])
    spans: dict[tuple[int, int], list[float]] = {}  # (arc after the switch, joint): distances

    def switch(k: int, j: int) -> bool:
        before, after = kinds[k - 1], kinds[k]
        return ({before[j], after[j]} == {"+", "-"} and before[1 - j] == after[1 - j]
                and before[1 - j] in "+-")

    for t, joint in places:
        k = _arc_at(edges, t)
        near = [(abs(edges[s] - t), s) for s in (k, k + 1)
                if 0 < s < len(kinds) and switch(s, joint)]
        if near:
            distance, s = min(near)
            spans.setdefault((s, joint), []).append(distance)
    if not spans and not dropped:
        return None
    lengths = {}
    for (s, joint), distances in spans.items():
        wanted = sum(distances) if len(distances) > 1 else 2.0 * distances[0]
        length = min(max(wanted, INSERTED), 0.5 * durations[s - 1], 0.5 * durations[s])
        durations[s - 1] -= 0.5 * length
        durations[s] -= 0.5 * length
        lengths[s] = (joint, length)
    structure = []
    for k, (kind, duration) in enumerate(zip(kinds, durations)):
        if k in lengths:
            joint, length = lengths[k]
            structure.append((tuple("S" if i == joint else kind[i] for i in (0, 1)), length))
        structure.append((kind, float(duration)))
    return structure, len(lengths), dropped


def with_arcs_of_the_other_bound(kinds, durations, places):
    """A refined structure with an arc of the other bound at each place (t in s, joint).

    ``kinds`` and ``durations`` (s) are the refinement's arcs. Each arc is
    :data:`INSERTED` long, centred on its place.
    """
    edges = np.concatenate([[0.0], np.cumsum(durations)])
    inside = {}
    for t, joint in places:
        inside.setdefault(_arc_at(edges, t), []).append((t, joint))
    structure = []
    for k, (kind, duration) in enumerate(zip(kinds, durations)):
        t = edges[k]
        for at, joint in sorted(inside.get(k, [])):
            flipped = tuple({"+": "-", "-": "+"}[value] if i == joint else value
                            for i, value in enumerate(kind))
            structure += [(kind, max(at - t - 0.5 * INSERTED, 0.25 * INSERTED)),
                          (flipped, INSERTED)]
            t = at + 0.5 * INSERTED
        structure.append((kind, max(edges[k + 1] - t, 0.25 * INSERTED) if k in inside
                          else duration))
    return structure


def structure_text(kinds, *, shown: int = 12) -> str:
    """Arcs' kinds as text for messages, ``(+,-) | (S,+) | ...``.

    A structure of more than ``shown`` arcs shows its first and last
    ``shown // 2`` with the count of those left out between them.
    """
    texts = [f"({a},{b})" for a, b in kinds]
    if len(texts) > shown:
        half = shown // 2
        texts = texts[:half] + [f"... {len(texts) - 2 * half} more ..."] + texts[-half:]
    return " | ".join(texts)

__dir__ = public_dir(__all__)
