"""Report (the presentation layer): write the figures, the animation and the paper's values.

``somersault reproduce``, ``somersault plot`` and
``somersault animate`` are thin wrappers over these functions. Every file
appears whole or not at all (written under a temporary name and renamed into
place), and each phase is logged at INFO on the ``somersault`` loggers
(nothing is printed). Requires the ``figures`` extra.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np

from ._namespace import public_dir
from ._output import atomic_path, write_text_atomically
from ._validation import check_plan, flag, integer_option, output_folder
from .animation import write_animation
from .errors import UnreachableTargetError
from .figures import Plot, motion_figures
from .paper import EXAMPLE, Comparison, PaperExample, compare_with_paper
from .planners import plan as make_plan
from .simulation import Simulation, simulate

__all__ = ["write_figures", "save_figures", "write_animation", "reproduce", "Reproduction",
           "report_markdown", "CAPTIONS", "DPI_RANGE"]

logger = logging.getLogger(__name__)

DPI_RANGE = (50, 1200)
"""Accepted resolutions of the PNG files (dots per inch)."""

#: One-line captions of the files ``reproduce`` writes, by stem: (title, caption).
CAPTIONS = {
    "fig2_regions": (
        "Fig. 2: phase 1 to the reduced-order surface",
        "Phase 1 in the joint-error plane: from x0 along a 45° line to the reduced-order "
        "surface q1 = q2 (bold red: the example, which starts in region 2)."),
    "fig3_h_functions": (
        "Fig. 3: h1(η) and h2(η)",
        "The functions h1, h2 of eqs. (16), (20) after the branch correction of eq. (17); "
        "faint: the same with the plain arctangent, which jumps at η = ±π."),
    "fig4_phase_portrait": (
        "Fig. 4: q3 against η",
        "The (η, q3) phase portrait: families I (u = −u_m) and II (u = +u_m); the planned "
        "path's last arc runs along an invariant manifold (dashed) into the origin."),
    "fig5a_states": (
        "Fig. 5(a): the states",
        "The state errors q1, q2, q3 of the independently simulated motion; dotted lines at "
        "the switching times t1, t2."),
    "fig5b_inputs": (
        "Fig. 5(b): the control inputs",
        "The joint rates u1, u2: bang-bang at ±u_m, switching at t1 and t2."),
    "fig5c_filmstrip": (
        "Fig. 5(c): the motion",
        "The three-link figure at equal time steps, each about its fixed CG; the head marks "
        "the shoulder end of the trunk, the scale bar is in metres."),
    "animation": (
        "Animation: the motion about the fixed CG",
        "The motion in real time, with the arm tip's trace; the last frame is held for a "
        "second."),
}


def _dpi(value: object) -> int:
    return integer_option("dpi", value, *DPI_RANGE)


def save_figures(figures: Mapping[str, Plot], out_dir: str | Path, *,
                 formats: Sequence[str] = ("png", "svg"), dpi: int = 300) -> list[Path]:
    """Save each figure as ``<name>.<format>`` in ``out_dir``, each file atomically.

    Parameters
    ----------
    figures : mapping of str to Plot
        The figures by file stem.
    out_dir : str or Path
        Created if needed.
    formats : sequence of str
        matplotlib formats, e.g. ``"png"``, ``"svg"``, ``"pdf"``.
    dpi : int
        Resolution of raster formats (dots per inch), in :data:`DPI_RANGE`;
        a PNG is ``figsize × dpi`` pixels.

    Returns
    -------
    list of Path
        The files written. A failure leaves no partial file: the files saved
        before it are complete, and an earlier file of the failing name is
        untouched.
    """
    dpi = _dpi(dpi)
    out_dir = output_folder("out", out_dir)
    written = []
    for name, plot in figures.items():
        for extension in formats:
            path = out_dir / f"{name}.{extension}"
            logger.info("writing %s", path.name)
            with atomic_path(path) as partial:
                plot.figure.savefig(partial, format=extension, dpi=dpi)
            written.append(path)
    return written


def write_figures(plan, out_dir: str | Path, *, simulation: Simulation | None = None,
                  formats: Sequence[str] = ("png", "svg"), dpi: int = 300) -> list[Path]:
    """Draw the figures of ``plan`` (:func:`~somersault.figures.motion_figures`) in every format.

    A two-switch plan gets Figs. 2–5(c) (``fig2_regions.png`` and so on); a
    motion of another method its states, inputs, filmstrip and a comparison
    with the two-switch plan between the same states, when that exists
    (planned here, with the same ``u_max`` and momentum).

    Parameters
    ----------
    dpi : int
        Resolution of the PNG files (dots per inch), an integer in
        :data:`DPI_RANGE`; default 300.

    Returns
    -------
    list of Path
        The files written (see :func:`save_figures`).

    Raises
    ------
    InvalidInputError
        ``plan`` is not a plan, ``dpi`` is not an integer in :data:`DPI_RANGE`,
        or ``out_dir`` cannot be made.
    """
    check_plan("plan", plan)
    dpi = _dpi(dpi)
    out_dir = output_folder("out", out_dir)
    two_switch = None if plan.method == "bang-bang" else _two_switch(plan)
    others = None if two_switch is None else {"two-switch": two_switch}
    return save_figures(motion_figures(plan, simulation, others=others), out_dir,
                        formats=formats, dpi=dpi)


def _two_switch(plan):
    """The two-switch plan between ``plan``'s states, or None if the target is out of its reach."""
    try:
        return make_plan(plan.body, plan.x0, plan.target, u_max=plan.u_max,
                         momentum=plan.momentum)
    except UnreachableTargetError:
        return None


@dataclass(frozen=True)
class Reproduction:
    """What :func:`reproduce` computed and wrote."""

    rows: list[Comparison]
    files: list[Path]
    report: Path

    @property
    def agrees(self) -> bool:
        """True if every computed value agrees with the paper (see :class:`Comparison`)."""
        return all(row.agrees for row in self.rows)


def _embedded(files: Sequence[Path]) -> list[str]:
    """The figures and the GIF among ``files`` as Markdown images, each with its caption."""
    lines = []
    names = {path.name for path in files}
    for path in files:
        if path.suffix not in (".png", ".gif") or path.stem not in CAPTIONS:
            continue
        title, caption = CAPTIONS[path.stem]
        label = title.split(":")[0]
        alternatives = [f"`{path.stem}{extension}`" for extension in (".svg", ".mp4")
                        if path.stem + extension in names]
        also = f" Also as {' and '.join(alternatives)}." if alternatives else ""
        lines += [f"![{title}]({path.name})", "", f"*{label}.* {caption}{also}", ""]
    return lines


def report_markdown(rows: Sequence[Comparison], files: Sequence[Path]) -> str:
    """The text of ``report.md``: the comparison table, the figures with captions, notes, files.

    The PNG figures and the GIF among ``files`` (those named in
    :data:`CAPTIONS`) are embedded as images by their file names, so the
    report reads on its own from the folder it is written to.
    """
    lines = [
        "# Nam & So (2003), section 5: the planar dive, reproduced",
        "",
        "Body `nam2003`: M = 40 kg, m1 = 10 kg, m2 = 15 kg, l1 = 0.6 m, l2 = 0.9 m, r = 0.15 m; "
        "P0 = 70 kg·m²/s, u_m = 4 rad/s; x0 = (−0.5, 0, −π/2), target (0, 0, 5π/2): "
        "1.5 somersaults.",
        "",
        "| quantity | paper | computed | difference |",
        "|---|---|---|---|",
    ]
    for row in rows:
        lines.append(f"| {row.quantity} [{row.unit}] | {row.paper:.4f} | {row.computed:.12g} | "
                     f"{row.difference:+.3e} |")
    lines += [
        "",
        "The final errors are those of an independent DOP853 simulation of eq. (3) under the "
        "planned input (the paper states they are zero, Fig. 5a).",
        "",
    ]
    figures = _embedded(files)
    if figures:
        lines += ["## Figures", "", *figures]
    lines += [
        "## Notes",
        "",
        "- **Fitted inertia.** The paper gives no moments of inertia. The preset uses "
        "J1 = J2 = 0 and J = 1.054 kg·m², fitted to the printed switching times; any J in "
        "[1.0537, 1.0545] kg·m² reproduces all three to four digits. The wider range "
        "[1.0533, 1.0549] kg·m² stated with the errata is too wide: at its ends T rounds to "
        "1.9255 and 1.9257 (docs/paper-notes.md §5).",
        "- **Corrections applied.** Eq. (2), (A.2), W4 and W5 carry the factor m0 on J1, J2 "
        "that the paper drops (docs/paper-notes.md §2); η(t2) is computed in closed form by "
        "inverting the branch-continuous arctangent of eq. (17), since the printed eq. (35) is "
        "garbled (docs/paper-notes.md §4); q3(t1) is a 20-point Gauss–Legendre quadrature "
        "(docs/paper-notes.md §3).",
        "",
        "## Files",
        "",
    ]
    lines += [f"- `{path.name}`" for path in files]
    return "\n".join(lines) + "\n"


def reproduce(out_dir: str | Path = "out", *, example: PaperExample = EXAMPLE,
              mp4: bool = True, dpi: int = 300) -> Reproduction:
    """Write every figure of the paper, the animation and ``report.md`` for its example.

    ``report.md`` is written last, and a ``report.md`` from an earlier run is
    removed first, so a folder with a report in it is a finished run.

    Parameters
    ----------
    out_dir : str or Path
        Output folder, created if needed.
    mp4 : bool
        Also write ``animation.mp4`` when an ffmpeg is available.
    dpi : int
        Resolution of the PNG figures (dots per inch), an integer in
        :data:`DPI_RANGE`; default 300.

    Raises
    ------
    InvalidInputError
        ``dpi`` out of range, or ``out_dir`` cannot be made.
    """
    dpi = _dpi(dpi)
    mp4 = flag("mp4", mp4)
    out_dir = output_folder("out", out_dir)
    report = out_dir / "report.md"
    if report.exists():
        logger.info("removing the report.md of an earlier run")
        report.unlink()
    logger.info("planning and simulating the paper's example")
    plan, _, rows = compare_with_paper(example)
    simulation = simulate(plan,
                          t_eval=np.linspace(0.0, plan.T, 400))
    files = write_figures(plan, out_dir, simulation=simulation, dpi=dpi)
    files += write_animation(plan, out_dir, stem="animation", mp4=mp4,
                             title="Nam & So (2003), Fig. 5(c): 1.5 somersaults")
    logger.info("writing %s", report.name)
    write_text_atomically(report, report_markdown(rows, files))
    return Reproduction(rows=rows, files=files + [report], report=report)

__dir__ = public_dir(__all__)
