"""Animation (the presentation layer): a planned motion, turning about its fixed CG or diving.

The three-link figure is drawn with the primitives of :mod:`somersault.figures`
(:func:`~somersault.figures.body_outline`, :func:`~somersault.figures.head_circle`,
:func:`~somersault.figures.head_handle`); the layers below never import this
module. Each frame is rendered once with matplotlib's Agg canvas; the frames
are written as an animated GIF with Pillow, and as an MP4 with the ffmpeg that
the ``imageio-ffmpeg`` package ships, when it is installed. Both hold the last
frame for a moment (``hold``) before they loop. Every file appears whole or not
at all (:func:`somersault._output.atomic_path`). Progress is logged at INFO on
the ``somersault.animation`` logger. Requires the ``figures`` extra.

A dive (:func:`render_frames` with a ``flight``) is drawn to scale by
:func:`dive_scene`: the platform's top is where the lowest body point is at
takeoff (the paper's takeoff posture is an armstand, hands down at the edge),
and the water where the lowest body point is at entry.
"""

from __future__ import annotations

import logging
import math
import subprocess
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Iterable, Iterator

import numpy as np
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.patches import Circle, Rectangle
from numpy.typing import NDArray

from ._namespace import public_dir
from ._output import atomic_path
from ._validation import check_plan, check_range, finite_scalar, flag, output_folder
from .figures import COLOURS, HEAD_STYLE, body_outline, head_circle, head_handle
from .kinematics import segment_positions
from .simulation import simulate

__all__ = ["default_frame_count", "render_frames", "animation_figure", "AnimationFigure",
           "write_animation", "dive_scene", "DiveScene", "PLATFORM_LENGTH", "TRACE_SAMPLES"]

logger = logging.getLogger(__name__)


PLATFORM_LENGTH = 6.0
"""m: length of the platform drawn behind its edge (a 10 m platform is 6 m long)."""

TRACE_SAMPLES = 8
"""Simulated samples per frame interval: the arm-tip trace is drawn through all of them."""

HOLD_LIMIT = 10.0
"""s: the longest hold of the last frame accepted."""


# -- the dive, to scale --------------------------------------------------------


@dataclass(frozen=True)
class DiveScene:
    """A dive laid out to scale in the vertical plane (x forwards, y up, m, takeoff CG at 0).

    Attributes
    ----------
    times : ndarray, shape (N,)
        Sample times (s), from 0 to the motion's T.
    cg : ndarray, shape (N, 2)
        The system CG on its parabola (:meth:`~somersault.dive.Flight.cg`), m.
    points : ndarray, shape (N, M, 2)
        Everything drawn of the body (:func:`~somersault.figures.body_outline`:
        trunk, arm, leg, head) at each time, m.
    platform : (float, float, float, float)
        The platform as (left, bottom, edge, top), m: its top is the lowest
        body point at takeoff, its edge is under that point (the hands of the
        armstand), it reaches :data:`PLATFORM_LENGTH` back and down to the
        water.
    water_level : float
        Height of the water (m): the lowest body point at entry (the motion's
        last posture with the CG at the flight time).
    flight_time : float
        T_f of the flight (s).
    """

    times: NDArray = field(repr=False)
    cg: NDArray = field(repr=False)
    points: NDArray = field(repr=False)
    platform: tuple[float, float, float, float]
    water_level: float
    flight_time: float

    @property
    def edge(self) -> float:
        """x of the platform's edge (m)."""
        return self.platform[2]

    @property
    def top(self) -> float:
        """Height of the platform's top (m)."""
        return self.platform[3]

    def intrusion(self) -> NDArray:
        """How far the body is inside the platform at each time (m, shape (N,)); 0 where clear.

        The depth of the deepest body point, measured to the nearer of the
        platform's top and edge.
        """
        left, bottom, edge, top = self.platform
        x, y = self.points[..., 0], self.points[..., 1]
        inside = (x > left) & (x < edge) & (y > bottom) & (y < top)
        depth = np.where(inside, np.minimum(edge - x, top - y), 0.0)
        return depth.max(axis=-1)

    def clearance(self) -> NDArray:
        """Distance of the body from the platform at each time (m, shape (N,)); 0 if touching."""
        _, _, edge, top = self.platform
        x, y = self.points[..., 0], self.points[..., 1]
        gap = np.hypot(np.maximum(x - edge, 0.0), np.maximum(y - top, 0.0))
        return gap.min(axis=-1)


def dive_scene(plan, flight, *, samples: int = 1001) -> DiveScene:
    """The platform, the water and the body of a dive, to scale (see :class:`DiveScene`).

    Parameters
    ----------
    plan
        The dive's motion (any plan with ``arcs``, ``T``, ``body``, ``x0``,
        ``momentum``), e.g. ``plan_dive(...).plan``; its T is the flight time.
    flight : Flight
        The CG's ballistic flight (:class:`~somersault.dive.Flight`).
    samples : int
        Number of evenly spaced times from 0 to T at which the body is
        simulated (:func:`~somersault.simulate`).

    Returns
    -------
    DiveScene
    """
    times = np.linspace(0.0, plan.T, samples)
    t, x = _simulated(plan, times)
    return _scene(plan, flight, t, x)


def _scene(plan, flight, t: NDArray, x: NDArray) -> DiveScene:
    cg = flight.cg(t)
    points = body_outline(segment_positions(plan.body, x)) + cg[:, None, :]
    lowest = int(np.argmin(points[0, :, 1]))
    edge, top = (float(v) for v in points[0, lowest])
    entry = body_outline(segment_positions(plan.body, x[-1])) + flight.cg(flight.flight_time)
    water = float(entry[:, 1].min())
    return DiveScene(times=t, cg=cg, points=points,
                     platform=(edge - PLATFORM_LENGTH, water, edge, top), water_level=water,
                     flight_time=flight.flight_time)


# -- frames ----------------------------------------------------------------------


def _simulated(plan, times: NDArray) -> tuple[NDArray, NDArray]:
    """The motion simulated at ``times``, each time once: (t (K,), x (K, 3))."""
    result = simulate(plan, t_eval=times)
    _, first = np.unique(result.t, return_index=True)
    return result.t[first], result.x[first]


def _frame_drawer(ax: Axes, plan, t: NDArray, x: NDArray, frame_index: NDArray,
                  scene: DiveScene | None, flight=None) -> tuple[Callable, dict]:
    """Draw everything fixed; return ``draw(i)``, moving the body to frame ``i``, and the artists.

    ``t``, ``x`` are the dense simulation; frame ``i`` is sample ``frame_index[i]``;
    the arm-tip trace runs through every sample up to it.
    """
    positions = segment_positions(plan.body, x)
    outline = body_outline(positions)
    handles = []
    if scene is None:
        centres = np.zeros((len(t), 2))
        radius = float(np.max(np.linalg.norm(outline, axis=-1)))
        ax.set_xlim(-1.12 * radius, 1.12 * radius)
        ax.set_ylim(-1.12 * radius, 1.12 * radius)
        ax.set_xlabel("horizontal position about the CG [m]")
        ax.set_ylabel("height about the CG [m]")
        stamp_at, stamp_align = (0.02, 0.98), "left"
    else:
        centres = scene.cg
        everything = scene.points.reshape(-1, 2)
        left = min(float(everything[:, 0].min()), scene.edge - 1.5) - 0.3
        right = float(everything[:, 0].max()) + 0.3
        bottom = scene.water_level - 0.8
        top = float(everything[:, 1].max()) + 0.4
        span = max(right - left, top - bottom)
        middle = 0.5 * (left + right)
        left, right = middle - 0.5 * span, middle + 0.5 * span
        bottom = min(bottom, top - span)
        top = bottom + span
        platform_left, _, edge, platform_top = scene.platform
        handles.append(ax.add_patch(Rectangle(
            (platform_left, scene.water_level), edge - platform_left,
            platform_top - scene.water_level, facecolor="0.6", edgecolor="0.35", lw=0.8,
            zorder=1, label="platform")))
        handles.append(ax.add_patch(Rectangle(
            (left, bottom), right - left, scene.water_level - bottom, facecolor="tab:cyan",
            edgecolor="none", alpha=0.45, zorder=1.2, label="water")))
        path = flight.cg(np.linspace(0.0, flight.flight_time, 200))
        handles.append(ax.plot(path[:, 0], path[:, 1], "--", color="0.4", lw=1.0,
                               label="CG parabola")[0])
        ax.set_xlim(left, right)
        ax.set_ylim(bottom, top)
        ax.set_xlabel("horizontal position [m]")
        ax.set_ylabel("height above the takeoff CG [m]")
        stamp_at, stamp_align = (0.98, 0.98), "right"
    ax.set_aspect("equal")
    body_line, = ax.plot([], [], color=COLOURS["body"], lw=7, solid_capstyle="round",
                         zorder=3, label="trunk")
    head = ax.add_patch(Circle((0.0, 0.0), 1.0, **{**HEAD_STYLE, "zorder": 2.9}))
    arm_line, = ax.plot([], [], color=COLOURS["arm"], lw=3.5, solid_capstyle="round",
                        zorder=3, label="arm")
    leg_line, = ax.plot([], [], color=COLOURS["leg"], lw=4, solid_capstyle="round", zorder=3,
                        label="leg")
    cg_dot, = ax.plot([], [], "o", color="k", ms=3.5, zorder=4, label="system CG")
    trace, = ax.plot([], [], color=COLOURS["arm"], lw=1.0, alpha=0.55, zorder=2,
                     label="arm-tip trace")
    stamp = ax.text(*stamp_at, "", transform=ax.transAxes, ha=stamp_align, va="top",
                    fontsize=10, family="monospace")
    scenery = handles
    handles = [body_line, head_handle(), arm_line, leg_line, cg_dot, trace, *scenery]
    legend = ax.figure.legend(handles, [h.get_label() for h in handles],
                              loc="outside lower center", ncols=3, fontsize=8, frameon=False)
    artists = {"trunk": body_line, "head": head, "arm": arm_line, "leg": leg_line,
               "cg": cg_dot, "trace": trace, "stamp": stamp, "legend": legend}
    if scenery:
        artists.update(zip(("platform", "water", "parabola"), scenery))
    tips = positions.arm_tip + centres
    centre, radius = head_circle(positions)
    centre = centre + centres

    def draw(i: int):
        k = int(frame_index[i])
        (dx, dy) = centres[k]

        def points(name):
            return getattr(positions, name)[k] + (dx, dy)

        hip, shoulder = points("hip"), points("shoulder")
        arm_tip, leg_tip = points("arm_tip"), points("leg_tip")
        body_line.set_data([hip[0], shoulder[0]], [hip[1], shoulder[1]])
        head.set_center(tuple(centre[k]))
        head.set_radius(float(radius[k]))
        arm_line.set_data([shoulder[0], arm_tip[0]], [shoulder[1], arm_tip[1]])
        leg_line.set_data([hip[0], leg_tip[0]], [hip[1], leg_tip[1]])
        cg_dot.set_data([dx], [dy])
        trace.set_data(tips[: k + 1, 0], tips[: k + 1, 1])
        stamp.set_text(f"t = {t[k]:6.3f} s\nθ = {x[k, 2]:6.3f} rad")

    return draw, artists


def default_frame_count(duration: float, fps: int) -> int:
    """Frames for real-time playback at ``fps``, at least 30 and at most 300."""
    return int(min(300, max(30, round(duration * fps))))


@dataclass(frozen=True)
class AnimationFigure:
    """The animation's figure, laid out once, and how to move it to each frame.

    Attributes
    ----------
    figure : Figure
        A bare figure on an Agg canvas, ``size_px`` pixels square at 100 dpi.
    times : ndarray, shape (frames,)
        The frames' times (s).
    samples : ndarray, shape (K,)
        The simulated times (s) the trace runs through, :data:`TRACE_SAMPLES`
        per frame interval.
    artists : dict
        ``"trunk"``, ``"head"``, ``"arm"``, ``"leg"``, ``"cg"``, ``"trace"``
        (the arm tip through every sample up to the frame), ``"stamp"``,
        ``"legend"`` (a figure legend naming each of them), and for a dive
        ``"platform"``, ``"water"``, ``"parabola"``.
    scene : DiveScene or None
        The dive's layout (None about a fixed CG).
    """

    figure: Figure
    times: NDArray = field(repr=False)
    samples: NDArray = field(repr=False)
    artists: dict = field(repr=False)
    scene: DiveScene | None = field(repr=False)
    _draw: Callable = field(repr=False)
    _canvas: FigureCanvasAgg = field(repr=False)
    _background: object = field(repr=False)
    _moving: tuple = field(repr=False)

    def draw(self, i: int) -> None:
        """Move the figure to frame ``i`` (0 <= i < len(times)) without rendering it."""
        self._draw(i)

    def render(self, i: int) -> NDArray:
        """Frame ``i`` as RGB pixels, shape (size_px, size_px, 3), uint8.

        Only what moves is drawn, over the fixed background rendered once.
        """
        self._draw(i)
        self._canvas.restore_region(self._background)
        for artist in self._moving:
            self.figure.draw_artist(artist)
        return np.asarray(self._canvas.buffer_rgba())[:, :, :3].copy()


def animation_figure(plan, *, frames: int = 48, title: str | None = None, size_px: int = 512,
                     flight=None) -> AnimationFigure:
    """Simulate ``plan`` densely and lay out its animation (see :func:`render_frames`).

    Raises
    ------
    ValueError
        ``frames`` < 2.
    """
    if frames < 2:
        raise ValueError(f"frames must be >= 2, got {frames!r}")
    dense = np.linspace(0.0, plan.T, (frames - 1) * TRACE_SAMPLES + 1)
    t, x = _simulated(plan, dense)
    frame_index = np.searchsorted(t, dense[::TRACE_SAMPLES]).clip(0, len(t) - 1)
    scene = None
    if flight is not None:
        scene = _scene(plan, flight, t, x)
        intrusion = scene.intrusion()
        if np.any(intrusion > 0.0):
            worst = int(np.argmax(intrusion))
            logger.warning("the body passes through the platform (%.2f m deep at t = %.3f s): "
                           "a larger horizontal takeoff velocity clears it",
                           intrusion[worst], t[worst])
    figure = Figure(figsize=(size_px / 100, size_px / 100), dpi=100, layout="constrained")
    canvas = FigureCanvasAgg(figure)
    ax = figure.add_subplot()
    ax.set_title(title or f"{plan.method} motion, T = {plan.T:.3f} s")
    draw, artists = _frame_drawer(ax, plan, t, x, frame_index, scene, flight)
    draw(0)
    # Lay the figure out once and render what stays still; a frame draws what moves over it.
    moving = tuple(sorted((artists[name] for name in ("trace", "head", "trunk", "arm", "leg",
                                                        "cg", "stamp")),
                          key=lambda artist: artist.get_zorder()))
    for artist in moving:
        artist.set_animated(True)
    canvas.draw()
    figure.set_layout_engine("none")
    background = canvas.copy_from_bbox(figure.bbox)
    return AnimationFigure(figure=figure, times=t[frame_index], samples=t, artists=artists,
                           scene=scene, _draw=draw, _canvas=canvas, _background=background,
                           _moving=moving)


def _frames(animation: AnimationFigure) -> Iterator[NDArray]:
    """Render the frames one by one, logging the progress every quarter."""
    frames = len(animation.times)
    logger.info("rendering %d animation frames", frames)
    quarters = {math.ceil(frames * q / 4): q for q in (1, 2, 3, 4)}
    for i in range(frames):
        yield animation.render(i)
        if i + 1 in quarters:
            logger.info("rendered %d of %d frames (%d %%)", i + 1, frames, 25 * quarters[i + 1])


def render_frames(plan, *, frames: int = 48, title: str | None = None,
                  size_px: int = 512, flight=None) -> tuple[np.ndarray, list[np.ndarray]]:
    """Render the animation of ``plan`` (any plan with ``arcs``, ``T``, ``body``, ``x0``).

    The motion is simulated once with :func:`~somersault.simulate`, at
    :data:`TRACE_SAMPLES` times per frame interval, and drawn from the model's
    kinematics: trunk, head (:func:`~somersault.figures.head_circle`), arm,
    leg, the system CG and the arm tip's trace through every simulated
    sample, each frame once, with a time stamp and a legend. With a
    ``flight`` (a :class:`~somersault.dive.Flight`) the figure flies along
    the CG's parabola from the platform to the water, drawn to scale by
    :func:`dive_scene` (a warning is logged if the body passes through the
    platform); otherwise it turns about its fixed CG.

    Parameters
    ----------
    frames : int
        Number of frames, >= 2, at evenly spaced times from 0 to T.
    size_px : int
        Width and height of each frame (pixels).

    Returns
    -------
    times : ndarray, shape (frames,)
        The frames' times (s).
    images : list of ndarray, each shape (size_px, size_px, 3), uint8
        The frames as RGB pixels.
    """
    animation = animation_figure(plan, frames=frames, title=title, size_px=size_px,
                                 flight=flight)
    return animation.times, list(_frames(animation))


# -- files -------------------------------------------------------------------------


def write_animation(plan, out_dir: str | Path, *, stem: str = "animation",
                    frames: int | None = None, fps: int = 25, mp4: bool = True,
                    title: str | None = None, flight=None, hold: float = 1.0) -> list[Path]:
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
    hold : float
        How long the last frame stays on before the GIF loops or the MP4 ends
        (s), in [0, 10].

    Returns
    -------
    list of Path
        The files written. Each appears complete or not at all; a failure
        leaves any earlier file of the same name untouched.
    """
    check_plan("plan", plan)
    mp4 = flag("mp4", mp4)
    out_dir = output_folder("out", out_dir)
    hold = check_range("hold", hold, finite_scalar("hold", hold), 0.0, HOLD_LIMIT, "s")
    if frames is None:
        frames = default_frame_count(plan.T, fps)
    _, images = render_frames(plan, frames=frames, title=title, flight=flight)
    gif = out_dir / f"{stem}.gif"
    logger.info("writing %s", gif.name)
    _write_gif(images, gif, fps, hold)
    written = [gif]
    if mp4:
        ffmpeg = _ffmpeg()
        if ffmpeg is None:
            logger.info("imageio-ffmpeg is not installed: wrote the GIF only")
        else:
            path = out_dir / f"{stem}.mp4"
            logger.info("writing %s", path.name)
            _write_mp4(images, path, fps, hold, ffmpeg=ffmpeg)
            written.append(path)
    return written


def _write_gif(images: Iterable[NDArray], path: Path, fps: int, hold: float) -> Path:
    """Write the RGB ``images`` as a looping GIF at ``fps``, the last one shown ``hold`` s."""
    from PIL import Image

    frame_ms = round(1000 / fps)
    last_ms = max(frame_ms, round(1000 * hold))

    def pictures() -> Iterator:
        previous = None
        for image in images:
            if previous is not None:
                yield _picture(Image, previous, frame_ms)
            previous = image
        if previous is None:
            raise ValueError("an animation needs at least one frame")
        yield _picture(Image, previous, last_ms)

    with atomic_path(path) as partial:
        sequence = pictures()
        first = next(sequence)
        # The rest is rendered as Pillow writes: an interruption leaves a partial file.
        first.save(partial, format="GIF", save_all=True, append_images=sequence, loop=0)
    return path


def _picture(Image, pixels: NDArray, duration_ms: int):
    picture = Image.fromarray(pixels)
    picture.info["duration"] = duration_ms
    return picture


def _ffmpeg() -> str | None:
    """The ffmpeg executable imageio-ffmpeg ships, or None if it is not installed."""
    try:
        import imageio_ffmpeg
    except ImportError:
        return None
    return imageio_ffmpeg.get_ffmpeg_exe()


def _write_mp4(images: Iterable[NDArray], path: Path, fps: int, hold: float, *,
               ffmpeg: str) -> Path:
    """Encode the RGB ``images`` as H.264 at ``fps``, the last repeated for ``hold`` s.

    ffmpeg writes to a temporary file (:func:`~somersault._output.atomic_path`);
    if anything fails or interrupts, the process is killed and waited for
    before the temporary file is removed.
    """
    repeats = round(hold * fps)
    with atomic_path(path) as partial:
        process = None
        try:
            last = None
            for image in images:
                if process is None:
                    process = _start_ffmpeg(ffmpeg, partial, image.shape, fps)
                _send(process, image)
                last = image
            if process is None:
                raise ValueError("an animation needs at least one frame")
            for _ in range(repeats):
                _send(process, last)
            process.stdin.close()
            message = process.stderr.read().decode(errors="replace").strip()
            if process.wait() != 0:
                raise OSError(f"ffmpeg could not write {path.name} (exit code "
                              f"{process.returncode}): {message}")
        except BaseException:
            if process is not None:
                if process.poll() is None:
                    process.kill()
                process.wait()
            raise
        finally:
            if process is not None:
                for pipe in (process.stdin, process.stderr):
                    pipe.close()
    return path


def _start_ffmpeg(ffmpeg: str, path: Path, shape: tuple[int, ...], fps: int) -> subprocess.Popen:
    height, width = shape[:2]
    command = [ffmpeg, "-y", "-v", "error", "-f", "rawvideo", "-vcodec", "rawvideo",
               "-s", f"{width}x{height}", "-pix_fmt", "rgb24", "-r", str(fps), "-i", "-",
               "-an", "-vcodec", "libx264", "-pix_fmt", "yuv420p",
               "-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2", "-f", "mp4", str(path)]
    # Its own session: a Ctrl-C reaches Python only, which then stops ffmpeg itself.
    return subprocess.Popen(command, stdin=subprocess.PIPE, stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE, start_new_session=True)


def _send(process: subprocess.Popen, image: NDArray) -> None:
    try:
        process.stdin.write(np.ascontiguousarray(image, dtype=np.uint8).tobytes())
    except BrokenPipeError:
        process.wait()
        message = process.stderr.read().decode(errors="replace").strip()
        raise OSError(f"ffmpeg stopped reading frames (exit code {process.returncode}): "
                      f"{message}") from None

__dir__ = public_dir(__all__)
