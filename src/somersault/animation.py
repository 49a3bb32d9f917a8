"""An animation of a planned motion: the three-link figure turning about its fixed CG.

Presentation only (the core never imports it). Each frame is rendered once
with matplotlib's Agg canvas; the frames are written as an animated GIF with
Pillow, and as an MP4 with the ffmpeg that the ``imageio-ffmpeg`` package
ships, when it is installed. Requires the ``figures`` extra.
"""

from __future__ import annotations

import logging
from pathlib import Path
from typing import Callable

import numpy as np
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from ._validation import output_folder
from .figures import COLOURS, _postures
from .kinematics import SegmentPositions
from .simulation import simulate

__all__ = ["default_frame_count", "render_frames", "write_animation"]

logger = logging.getLogger(__name__)


PLATFORM_BELOW_CG = 1.0
"""m: the platform (and, at entry, the water) is drawn this far below the CG (see dive.Flight)."""


def _frame_drawer(ax: Axes, plan, times: np.ndarray, states: np.ndarray,
                  flight=None) -> Callable:
    postures = _postures(plan.body, states)
    radius = max(float(np.max(np.linalg.norm(np.array(
        [getattr(p, f) for f in SegmentPositions.__dataclass_fields__]), axis=-1)))
        for p in postures)
    if flight is None:
        centres = np.zeros((len(times), 2))
        ax.set_xlim(-1.15 * radius, 1.15 * radius)
        ax.set_ylim(-1.15 * radius, 1.15 * radius)
        ax.set_xlabel("horizontal position about the CG [m]")
        ax.set_ylabel("height about the CG [m]")
        ax.plot([0.0], [0.0], "o", color="k", ms=4, label="system CG (fixed)")
    else:
        centres = flight.cg(times)
        water = -flight.drop - PLATFORM_BELOW_CG
        path = flight.cg(np.linspace(0.0, times[-1], 200))
        left = min(path[:, 0].min(), 0.0) - radius - 2.5
        right = max(path[:, 0].max(), 0.0) + radius + 1.0
        ax.fill_between([left, 0.3], [-PLATFORM_BELOW_CG - 0.6] * 2, [-PLATFORM_BELOW_CG] * 2,
                        color="0.55", label="platform")
        ax.fill_between([left, right], [water - 1.5] * 2, [water] * 2, color="tab:cyan",
                        alpha=0.4, label="water")
        ax.plot(path[:, 0], path[:, 1], "--", color="0.4", lw=1.0, label="CG parabola")
        ax.set_xlim(left, right)
        ax.set_ylim(water - 1.5, max(path[:, 1].max(), 0.0) + radius + 0.5)
        ax.set_xlabel("horizontal position [m]")
        ax.set_ylabel("height above the takeoff CG [m]")
    ax.set_aspect("equal")
    body_line, = ax.plot([], [], color=COLOURS["body"], lw=7, solid_capstyle="round")
    arm_line, = ax.plot([], [], color=COLOURS["arm"], lw=3.5, solid_capstyle="round",
                        label="arm")
    leg_line, = ax.plot([], [], color=COLOURS["leg"], lw=4, solid_capstyle="round", label="leg")
    cg_dot, = ax.plot([], [], "o", color="k", ms=3)
    trail, = ax.plot([], [], color=COLOURS["arm"], lw=0.8, alpha=0.4)
    stamp = ax.text(0.02, 0.97, "", transform=ax.transAxes, va="top", fontsize=10,
                    family="monospace")
    ax.legend(loc="lower right" if flight is None else "center left", fontsize=8)
    tips = np.array([p.arm_tip for p in postures]) + centres

    def draw(i: int):
        p, (dx, dy) = postures[i], centres[i]
        body_line.set_data([p.hip[0] + dx, p.shoulder[0] + dx], [p.hip[1] + dy, p.shoulder[1] + dy])
        arm_line.set_data([p.shoulder[0] + dx, p.arm_tip[0] + dx],
                          [p.shoulder[1] + dy, p.arm_tip[1] + dy])
        leg_line.set_data([p.hip[0] + dx, p.leg_tip[0] + dx], [p.hip[1] + dy, p.leg_tip[1] + dy])
        cg_dot.set_data([dx], [dy])
        trail.set_data(tips[: i + 1, 0], tips[: i + 1, 1])
        stamp.set_text(f"t = {times[i]:6.3f} s\nθ = {states[i, 2]:6.3f} rad")
        return body_line, arm_line, leg_line, trail, stamp

    return draw


def default_frame_count(duration: float, fps: int) -> int:
    """Frames for real-time playback at ``fps``, at least 30 and at most 300."""
    return int(min(300, max(30, round(duration * fps))))


def render_frames(plan, *, frames: int = 48, title: str | None = None,
                  size_px: int = 512, flight=None) -> tuple[np.ndarray, list[np.ndarray]]:
    """Render the animation of ``plan`` (any plan with ``arcs``, ``T``, ``body``, ``x0``).

    The postures are simulated at ``frames`` evenly spaced times with
    :func:`~somersault.simulate` and drawn from the model's kinematics, each
    frame once, with a time stamp. With a ``flight`` (a
    :class:`~somersault.dive.Flight`) the figure flies along the CG's parabola
    in the vertical plane, from the platform to the water; otherwise it turns
    about its fixed CG.

    Returns
    -------
    times : ndarray, shape (frames,)
        The frames' times (s).
    images : list of ndarray, each shape (size_px, size_px, 3), uint8
        The frames as RGB pixels.
    """
    if frames < 2:
        raise ValueError(f"frames must be >= 2, got {frames!r}")
    times = np.linspace(0.0, plan.T, frames)
    result = simulate(plan.body, plan.x0, plan, momentum=plan.momentum, t_eval=times)
    _, first = np.unique(result.t, return_index=True)
    figure = Figure(figsize=(size_px / 100, size_px / 100), dpi=100, layout="constrained")
    canvas = FigureCanvasAgg(figure)
    ax = figure.add_subplot()
    ax.set_title(title or f"{plan.method} motion, T = {plan.T:.3f} s")
    draw = _frame_drawer(ax, plan, result.t[first], result.x[first], flight)
    draw(0)
    # Lay the figure out once; the frames only move lines and change the text.
    canvas.draw()
    figure.set_layout_engine("none")
    images = []
    for i in range(len(first)):
        draw(i)
        canvas.draw()
        images.append(np.asarray(canvas.buffer_rgba())[:, :, :3].copy())
    return result.t[first], images


def write_animation(plan, out_dir: str | Path, *, stem: str = "animation",
                    frames: int | None = None, fps: int = 25, mp4: bool = True,
                    title: str | None = None, flight=None) -> list[Path]:
    """Write ``stem.gif`` (always, with Pillow) and ``stem.mp4`` (when ffmpeg is available).

    Parameters
    ----------
    plan
        Any plan (see :func:`render_frames`).
    out_dir : str or Path
        Created if needed.
    frames : int, optional
        Number of frames; by default real-time playback at ``fps`` (at least 30).
    fps : int
        Frames per second of the files.
    mp4 : bool
        Also write an MP4 when imageio-ffmpeg is installed.
    flight : Flight, optional
        Draw the motion as a dive in the vertical plane (see :func:`render_frames`).

    Returns
    -------
    list of Path
        The files written.
    """
    from PIL import Image

    out_dir = output_folder("out", out_dir)
    if frames is None:
        frames = default_frame_count(plan.T, fps)
    _, images = render_frames(plan, frames=frames, title=title, flight=flight)
    gif = out_dir / f"{stem}.gif"
    pictures = [Image.fromarray(image) for image in images]
    pictures[0].save(gif, save_all=True, append_images=pictures[1:],
                     duration=round(1000 / fps), loop=0)
    written = [gif]
    if mp4:
        path = _write_mp4(images, out_dir / f"{stem}.mp4", fps)
        if path is not None:
            written.append(path)
    return written


def _write_mp4(images: list[np.ndarray], path: Path, fps: int) -> Path | None:
    try:
        import imageio_ffmpeg
    except ImportError:
        logger.info("imageio-ffmpeg is not installed: wrote the GIF only")
        return None
    height, width = images[0].shape[:2]
    writer = imageio_ffmpeg.write_frames(str(path), (width, height), fps=fps, codec="libx264",
                                         pix_fmt_out="yuv420p", macro_block_size=16)
    writer.send(None)  # start the ffmpeg process
    for image in images:
        writer.send(np.ascontiguousarray(image))
    writer.close()
    return path
