"""Write the paper's figures, the animation and a report of paper against computed values.

Presentation layer: ``somersault reproduce``, ``somersault plot`` and
``somersault animate`` are thin wrappers over these functions. Requires the
``figures`` extra.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

import numpy as np

from .animation import write_animation
from ._validation import output_folder
from .figures import motion_figures
from .paper import EXAMPLE, Comparison, PaperExample, compare_with_paper
from .simulation import Simulation, simulate

__all__ = ["write_figures", "write_animation", "reproduce", "Reproduction", "report_markdown"]


def write_figures(plan, out_dir: str | Path, *, simulation: Simulation | None = None,
                  formats: Sequence[str] = ("png", "svg")) -> list[Path]:
    """Draw the figures of ``plan`` (:func:`~somersault.figures.motion_figures`) in every format.

    A two-switch plan gets Figs. 2–5(c) (``fig2_regions.png`` and so on); a
    motion of another method its states, inputs, filmstrip and a comparison
    with the two-switch plan.

    Returns
    -------
    list of Path
        The files written.
    """
    out_dir = output_folder("out", out_dir)
    written = []
    for name, plot in motion_figures(plan, simulation).items():
        for extension in formats:
            path = out_dir / f"{name}.{extension}"
            plot.figure.savefig(path, dpi=100)
            written.append(path)
    return written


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


def report_markdown(rows: Sequence[Comparison], files: Sequence[Path]) -> str:
    """The text of ``report.md``: the comparison table, the notes and the list of files."""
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
        "## Notes",
        "",
        "- **Fitted inertia.** The paper gives no moments of inertia. The preset uses "
        "J1 = J2 = 0 and J = 1.054 kg·m², fitted to the printed switching times; any J in "
        "[1.0537, 1.0545] kg·m² reproduces all three to four digits (ERRATA §5 states the wider "
        "range [1.0533, 1.0549], at whose ends T rounds to 1.9255 and 1.9257).",
        "- **Errata applied.** Eq. (2), (A.2), W4 and W5 carry the factor m0 on J1, J2 that the "
        "paper drops (ERRATA §2); η(t2) is computed in closed form by inverting the "
        "branch-continuous arctangent of eq. (17), since the printed eq. (35) is garbled "
        "(ERRATA §4); q3(t1) is a 20-point Gauss–Legendre quadrature (ERRATA §3). "
        "See docs/paper-notes.md.",
        "",
        "## Files",
        "",
    ]
    lines += [f"- `{path.name}`" for path in files]
    return "\n".join(lines) + "\n"


def reproduce(out_dir: str | Path = "out", *, example: PaperExample = EXAMPLE,
              mp4: bool = True) -> Reproduction:
    """Write every figure of the paper, the animation and ``report.md`` for its example.

    Parameters
    ----------
    out_dir : str or Path
        Output folder, created if needed.
    mp4 : bool
        Also write ``animation.mp4`` when an ffmpeg is available.
    """
    out_dir = Path(out_dir)
    plan, _, rows = compare_with_paper(example)
    simulation = simulate(plan.body, plan.x0, plan, momentum=plan.momentum,
                          t_eval=np.linspace(0.0, plan.T, 400))
    files = write_figures(plan, out_dir, simulation=simulation)
    files += write_animation(plan, out_dir, stem="animation", mp4=mp4,
                             title="Nam & So (2003), Fig. 5(c): 1.5 somersaults")
    report = out_dir / "report.md"
    report.write_text(report_markdown(rows, files), encoding="utf-8")
    return Reproduction(rows=rows, files=files + [report], report=report)
