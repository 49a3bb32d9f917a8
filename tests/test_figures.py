"""Figures, animation and `somersault reproduce`: content, layout and the files written."""

from __future__ import annotations

import itertools
import logging
import math
import re
import subprocess
import sys
import xml.etree.ElementTree as ElementTree
from pathlib import Path

import numpy as np
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg
from PIL import Image

from somersault import Body, plan, simulate
from somersault.animation import (
    TRACE_SAMPLES,
    animation_figure,
    dive_scene,
    render_frames,
    write_animation,
)
from somersault.cli import EXIT_FAILED, main
from somersault.dive import Dive, Flight, plan_dive
from somersault.errors import InvalidInputError
from somersault.kinematics import segment_positions
from somersault.figures import (
    LABELS,
    MOST_SWITCH_LABELS,
    motion_figures,
    paper_figures,
    plot_filmstrip,
    plot_h_functions,
    plot_inputs,
    plot_phase_portrait,
    plot_regions,
    plot_states,
)
from somersault import report as report_module
from somersault.report import CAPTIONS, reproduce, save_figures, write_figures

from .conftest import REPRODUCTION

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def simulation(paper_plan):
    return simulate(paper_plan.body, paper_plan.x0, paper_plan, momentum=70.0,
                    t_eval=np.linspace(0.0, paper_plan.T, 200))


@pytest.fixture(scope="module")
def figures(paper_plan, simulation):
    return paper_figures(paper_plan, simulation)


def test_fig2_regions_surface_and_the_examples_phase_one(paper_plan):
    plot = plot_regions(paper_plan)
    x, y = plot.artists["surface"].get_data()
    np.testing.assert_array_equal(x, y)
    assert sorted(label.get_text() for label in plot.artists["labels"]) == [
        "Reg. 1", "Reg. 2", "Reg. 3", "Reg. 4"]
    assert len(plot.artists["arrows"]) == 8
    example = plot.artists["example"]
    assert example.xyann == (-0.5, 0.0)  # x0 − target
    assert example.xy == (pytest.approx(paper_plan.eta1), pytest.approx(paper_plan.eta1))
    arrow = plot.artists["arrows"][0]
    assert example.arrow_patch.get_linewidth() > arrow.arrow_patch.get_linewidth()
    assert "Reg. 2" in plot.artists["example_start"].get_label()
    assert "[rad]" in plot.ax.get_xlabel() and "[rad]" in plot.ax.get_ylabel()
    assert "Fig. 2" in plot.ax.get_title()


def test_fig3_h_functions_are_the_closed_forms_and_continuous(paper_plan):
    plot = plot_h_functions(paper_plan)
    reduced = paper_plan.reduced
    for name, direction in (("h1", -1), ("h2", 1)):
        eta, h = plot.artists[name].get_data()
        assert eta.min() <= -2 * math.pi and eta.max() >= 2 * math.pi
        np.testing.assert_allclose(h, reduced.h(eta, direction))
        assert np.max(np.abs(np.diff(h))) < 0.1  # continuous after eq. (17)
        _, raw = plot.artists[f"{name}_uncorrected"].get_data()
        assert np.isnan(raw).sum() >= 2  # broken at the jumps, η = ±π
        assert plot.artists[f"{name}_uncorrected"].get_alpha() < 0.5  # faint
    assert len(plot.ax.get_legend().get_texts()) == 4
    assert "Fig. 3" in plot.ax.get_title()


def test_fig4_families_manifolds_and_the_planned_path(paper_plan):
    plot = plot_phase_portrait(paper_plan, constants=np.linspace(-12, 12, 13))
    assert len(plot.artists["I"]) == len(plot.artists["II"]) == 13
    for family, direction in (("manifold_I", -1), ("manifold_II", 1)):
        eta, q3 = plot.artists[family].get_data()
        np.testing.assert_allclose(q3, paper_plan.reduced.h(eta, direction))
        assert plot.artists[family].get_linewidth() > plot.artists["I"][0].get_linewidth()
    eta, q3 = plot.artists["example"].get_data()
    assert (eta[0], q3[0]) == (pytest.approx(paper_plan.eta1), pytest.approx(paper_plan.q3_t1))
    assert (eta[-1], q3[-1]) == (pytest.approx(0.0, abs=1e-12), pytest.approx(0.0, abs=1e-12))
    assert eta.min() == pytest.approx(paper_plan.eta2, abs=1e-2)  # the switch
    points_eta, _ = plot.artists["points"].get_data()
    assert points_eta[1] == pytest.approx(paper_plan.eta2, abs=1e-12)
    assert [t.get_text() for t in plot.artists["point_labels"]] == ["t1", "t2", "T"]


def test_fig5a_and_5b_show_the_simulation(paper_plan, simulation):
    states = plot_states(simulation, switching_times=paper_plan.switching_times)
    for i, name in enumerate(("q1", "q2", "q3")):
        t, q = states.artists[name].get_data()
        np.testing.assert_array_equal(t, simulation.t)
        np.testing.assert_allclose(q, simulation.x[:, i] - paper_plan.target[i])
    assert [line.get_xdata()[0] for line in states.artists["switches"]] == list(
        paper_plan.switching_times)
    inputs = plot_inputs(simulation, switching_times=paper_plan.switching_times)
    for i, name in enumerate(("u1", "u2")):
        _, u = inputs.artists[name].get_data()
        assert set(np.unique(u)) == {-4.0, 4.0}
        assert inputs.artists[name].get_drawstyle() == "steps-post"
    assert "[rad/s]" in inputs.ax.get_ylabel() and "[s]" in inputs.ax.get_xlabel()


def test_fig5c_filmstrip_frames_come_from_the_kinematics(paper_plan):
    plot = plot_filmstrip(paper_plan, frames=7)
    frames = plot.artists["frames"]
    assert len(frames) == 7 and len(plot.artists["stamps"]) == 7
    assert plot.artists["stamps"][-1].get_text().startswith(f"t = {paper_plan.T:.2f} s")
    # Each frame is drawn about its own CG, and the limbs have the model's lengths.
    for frame in frames:
        (x_cg,), (y_cg,) = frame["cg"].get_data()
        assert y_cg == 0.0
        arm_x, arm_y = frame["arm"].get_data()
        assert math.hypot(arm_x[1] - arm_x[0], arm_y[1] - arm_y[0]) == pytest.approx(
            2 * paper_plan.body.l1)
    assert "Fig. 5(c)" in plot.ax.get_title()


def _densified(points, per_segment=40):
    """Points along the polyline through ``points`` (N, 2), so crossings of a box are seen."""
    points = np.asarray(points, dtype=float)
    s = np.linspace(0.0, 1.0, per_segment, endpoint=False)[:, None]
    pieces = [a + s * (b - a) for a, b in zip(points[:-1], points[1:])]
    return np.concatenate([*pieces, points[-1:]])


def _inside(pixels, box, pad=0.0):
    return ((pixels[:, 0] > box.x0 - pad) & (pixels[:, 0] < box.x1 + pad)
            & (pixels[:, 1] > box.y0 - pad) & (pixels[:, 1] < box.y1 + pad))


def _all_texts(figure):
    texts = []
    for ax in figure.axes:
        texts += [ax.get_title(), ax.get_xlabel(), ax.get_ylabel(),
                  *(t.get_text() for t in ax.texts)]
        texts += [t.get_text() for t in ax.get_xticklabels() + ax.get_yticklabels()]
        legend = ax.get_legend()
        if legend is not None:
            texts += [t.get_text() for t in legend.get_texts()]
    for legend in figure.legends:
        texts += [t.get_text() for t in legend.get_texts()]
    return texts


def test_one_notation_with_psi_for_the_joints_in_every_figure(figures):
    assert r"\psi_{1,\mathrm{target}}" in LABELS["q1"]
    assert r"\theta_{\mathrm{target}}" in LABELS["q3"]
    for name, plot in figures.items():
        text = " ".join(_all_texts(plot.figure))
        assert "φ" not in text and "phi" not in text, name
    assert figures["fig2_regions"].ax.get_xlabel() == LABELS["q1"] + " [rad]"
    assert figures["fig2_regions"].ax.get_ylabel() == LABELS["q2"] + " [rad]"
    assert figures["fig4_phase_portrait"].ax.get_ylabel() == LABELS["q3"] + " [rad]"
    assert figures["fig4_phase_portrait"].ax.get_xlabel() == LABELS["eta"] + " [rad]"
    assert figures["fig3_h_functions"].ax.get_xlabel() == LABELS["eta"] + " [rad]"
    states = [t.get_text() for t in figures["fig5a_states"].ax.get_legend().get_texts()]
    assert states == [LABELS["q1"], LABELS["q2"], LABELS["q3"]]


def test_fig3_states_the_momentum_and_the_joint_speed_with_units(paper_plan):
    title = plot_h_functions(paper_plan).ax.get_title()
    assert "$P_0$ = 70 kg·m²/s" in title and "$u_m$ = 4 rad/s" in title


def test_fig4_the_last_arc_is_seen_to_run_on_its_manifold(figures, paper_plan):
    plot = figures["fig4_phase_portrait"]
    path = plot.artists["example"]
    eta, q3 = path.get_data()
    after = slice(int(np.argmin(eta)), None)  # from the switch at η(t2) to the origin
    last = -paper_plan.first_direction  # the family of the last arc: II (+1) for "-+"
    np.testing.assert_allclose(q3[after], paper_plan.reduced.h(eta[after], last), atol=1e-9)
    manifold = plot.artists["manifold_II" if last > 0 else "manifold_I"]
    m_eta, m_q3 = manifold.get_data()
    np.testing.assert_allclose(np.interp(eta[after], m_eta, m_q3), q3[after], atol=1e-3)
    for name in ("manifold_I", "manifold_II"):  # drawn on top of the path, dashed
        line = plot.artists[name]
        assert line.get_zorder() > path.get_zorder() and line.get_linestyle() == "--"


@pytest.mark.parametrize("example", ["paper", "mirrored"])
def test_fig4_point_labels_cover_neither_their_points_nor_the_curves(figures, nam2003, example):
    if example == "paper":
        plot = figures["fig4_phase_portrait"]
    else:  # the other order of arcs, the other way round, from region 3
        plot = plot_phase_portrait(plan(nam2003, (0.3, -0.2, 1.0), (0.1, 0.1, -2.0), u_max=3.0,
                                        momentum=-40.0))
    ax = plot.ax
    renderer = _renderer(plot.figure)
    curves = np.concatenate([np.column_stack(plot.artists[name].get_data())
                             for name in ("example", "manifold_I", "manifold_II")])
    pixels = ax.transData.transform(curves)
    radius = 0.5 * plot.artists["points"].get_markersize() * plot.figure.dpi / 72
    for label in plot.artists["point_labels"]:
        box = label.get_window_extent(renderer)
        assert not _inside(pixels, box, pad=1.0).any(), label.get_text()
        x, y = ax.transData.transform(label.xy)
        gap = math.hypot(max(box.x0 - x, 0.0, x - box.x1), max(box.y0 - y, 0.0, y - box.y1))
        assert gap > radius, label.get_text()  # the marker's disc is clear of the text


@pytest.mark.parametrize("name", ["fig2_regions", "fig4_phase_portrait", "fig5c_filmstrip"])
def test_legends_outside_are_a_thin_strip_below_the_axes(figures, name):
    plot = figures[name]
    renderer = _renderer(plot.figure)
    legend = plot.artists["legend"]
    assert legend in plot.figure.legends
    box, axes, frame = (legend.get_window_extent(renderer), plot.ax.get_window_extent(renderer),
                        plot.figure.bbox)
    assert box.y1 <= axes.y0 and box.height < 0.2 * frame.height
    assert axes.width > 0.8 * frame.width  # the legend takes none of the width


@pytest.mark.parametrize("name, curves", [("fig3_h_functions", ("h1", "h2")),
                                          ("fig5a_states", ("q1", "q2", "q3")),
                                          ("fig5b_inputs", ("u1", "u2"))])
def test_legends_inside_cover_no_curve(figures, name, curves):
    plot = figures[name]
    renderer = _renderer(plot.figure)
    box = plot.ax.get_legend().get_window_extent(renderer)
    for curve in curves:
        line = plot.artists[curve]
        x, y = line.get_data()
        if line.get_drawstyle() == "steps-post":
            x, y = np.repeat(x, 2)[1:], np.repeat(y, 2)[:-1]
        pixels = plot.ax.transData.transform(_densified(np.column_stack([x, y]), 8))
        assert not _inside(pixels, box).any(), curve


def test_fig5_switching_times_are_named_at_the_top_of_their_lines(paper_plan, simulation):
    for plot in (plot_states(simulation, switching_times=paper_plan.switching_times),
                 plot_inputs(simulation, switching_times=paper_plan.switching_times)):
        names = plot.artists["switch_names"]
        assert [t.get_text() for t in names.get_xticklabels()] == ["t1", "t2"]
        np.testing.assert_allclose(names.get_xticks(), paper_plan.switching_times)
        renderer = _renderer(plot.figure)
        axes = plot.ax.get_window_extent(renderer)
        for text, line in zip(names.get_xticklabels(), plot.artists["switches"]):
            box = text.get_window_extent(renderer)
            x, _ = plot.ax.transData.transform((line.get_xdata()[0], 0.0))
            assert box.x0 < x < box.x1 and axes.y1 - 1 <= box.y0 < axes.y1 + 10
        assert plot.ax.title.get_window_extent(renderer).y0 >= box.y1


def test_many_switching_times_are_named_as_far_as_they_stay_readable(simulation):
    times = np.linspace(0.05, 1.85, 40)
    plot = plot_states(simulation, switching_times=times)
    assert len(plot.artists["switches"]) == 40
    names = plot.artists["switch_names"]
    labels = names.get_xticklabels()
    assert 2 <= len(labels) <= MOST_SWITCH_LABELS and labels[0].get_text() == "t1"
    for text, tick in zip(labels, names.get_xticks()):  # each name is its own time's
        assert tick == pytest.approx(times[int(text.get_text()[1:]) - 1])
    renderer = _renderer(plot.figure)
    for a, b in itertools.combinations(labels, 2):
        assert not a.get_window_extent(renderer).overlaps(b.get_window_extent(renderer))


def _drawn_points(frame):
    """Points along everything drawn of one filmstrip frame (m)."""
    points = [_densified(frame[name].get_xydata()) for name in ("body", "arm", "leg")]
    head = frame["head"]
    angle = np.linspace(0.0, 2 * math.pi, 72)
    points.append(np.array(head.center) + head.get_radius() * np.column_stack(
        [np.cos(angle), np.sin(angle)]))
    return np.concatenate(points)


def test_fig5c_a_head_marks_the_shoulder_end_of_each_trunk(paper_plan):
    plot = plot_filmstrip(paper_plan, frames=7)
    for frame in plot.artists["frames"]:
        hip, shoulder = frame["body"].get_xydata()
        head = frame["head"]
        assert head.get_radius() == pytest.approx(paper_plan.body.r)
        axis = (shoulder - hip) / np.linalg.norm(shoulder - hip)
        np.testing.assert_allclose(head.center, shoulder + head.get_radius() * axis, atol=1e-12)
    legend = [t.get_text() for t in plot.artists["legend"].get_texts()]
    assert legend == ["trunk", "head", "arm", "leg", "system CG"]


def test_fig5c_limits_are_the_drawings_and_a_scale_bar_gives_metres(figures):
    plot = figures["fig5c_filmstrip"]
    frames = plot.artists["frames"]
    drawn = np.concatenate([_drawn_points(frame) for frame in frames])
    low, high = drawn.min(axis=0), drawn.max(axis=0)
    height = high[1] - low[1]
    (x0, x1), (y0, y1) = plot.ax.get_xlim(), plot.ax.get_ylim()
    for margin in (low[0] - x0, x1 - high[0], low[1] - y0, y1 - high[1]):
        assert 0.0 < margin < 0.05 * height
    bar, label = plot.artists["scale_bar"], plot.artists["scale_label"]
    (a, b), (ya, yb) = bar.get_data()
    assert ya == yb and label.get_text() == f"{b - a:g} m" and 0.2 * height < b - a < height
    renderer = _renderer(plot.figure)
    pixels = plot.ax.transData.transform(drawn)
    for artist in (bar, label):  # clear of every posture
        assert not _inside(pixels, artist.get_window_extent(renderer)).any()
    # No empty bands: what is drawn fills the figure's height.
    assert plot.figure.get_tightbbox(renderer).height > 0.93 * plot.figure.get_figheight()


def _renderer(figure):
    canvas = FigureCanvasAgg(figure)
    canvas.draw()
    return canvas.get_renderer()


def _text_extents(figure):
    renderer = _renderer(figure)
    boxes = []
    for ax in figure.axes:
        texts = [ax.title, ax.xaxis.label, ax.yaxis.label, *ax.texts]
        for axes in (ax, *ax.child_axes):  # the switching times' names are a child axis
            for axis in (axes.xaxis, axes.yaxis):
                low, high = sorted(axis.get_view_interval())
                texts += [tick.label1 for tick in axis.get_major_ticks()
                          if low <= tick.get_loc() <= high and tick.label1.get_visible()]
                texts += [tick.label2 for tick in axis.get_major_ticks()
                          if low <= tick.get_loc() <= high and tick.label2.get_visible()]
        boxes += [(t.get_text(), t.get_window_extent(renderer)) for t in texts
                  if t.get_visible() and t.get_text()]
        legend = ax.get_legend()
        if legend is not None:
            boxes.append(("legend", legend.get_window_extent(renderer)))
    boxes += [("figure legend", legend.get_window_extent(renderer)) for legend in figure.legends]
    return boxes, figure.bbox


@pytest.mark.parametrize("name", ["fig2_regions", "fig3_h_functions", "fig4_phase_portrait",
                                  "fig5a_states", "fig5b_inputs", "fig5c_filmstrip"])
def test_no_text_overlaps_and_everything_is_inside_the_figure_at_100_dpi(figures, name):
    figure = figures[name].figure
    assert figure.dpi == 100
    boxes, frame = _text_extents(figure)
    for text, box in boxes:
        assert frame.x0 - 1 <= box.x0 and box.x1 <= frame.x1 + 1, f"{text!r} sticks out"
        assert frame.y0 - 1 <= box.y0 and box.y1 <= frame.y1 + 1, f"{text!r} sticks out"
    for (a, box_a), (b, box_b) in itertools.combinations(boxes, 2):
        assert not box_a.overlaps(box_b), f"{a!r} overlaps {b!r}"


def test_animation_frames_have_time_stamps_and_move(paper_plan):
    times, images = render_frames(paper_plan, frames=30)
    assert len(images) == 30 and times[0] == 0.0 and times[-1] == pytest.approx(paper_plan.T)
    assert images[0].shape == (512, 512, 3) and images[0].dtype == np.uint8
    assert not np.array_equal(images[0], images[15])


def test_a_frame_drawn_over_the_still_background_is_the_full_drawing(paper_plan):
    animation = animation_figure(paper_plan, frames=4)
    fast = animation.render(2)
    for artist in animation.figure.findobj(lambda artist: artist.get_animated()):
        artist.set_animated(False)
    canvas = FigureCanvasAgg(animation.figure)
    canvas.draw()  # everything drawn anew, the moving parts at frame 2
    np.testing.assert_array_equal(fast, np.asarray(canvas.buffer_rgba())[:, :, :3])
    assert not np.array_equal(fast, animation.render(3))


def test_the_animation_names_every_element_it_draws(paper_plan):
    animation = animation_figure(paper_plan, frames=3)
    labels = [t.get_text() for t in animation.artists["legend"].get_texts()]
    assert labels == ["trunk", "head", "arm", "leg", "system CG", "arm-tip trace"]
    animation.draw(2)
    for name in ("trunk", "arm", "leg", "cg", "trace"):
        assert len(animation.artists[name].get_xdata()) >= 1, name
    head, (hip, shoulder) = animation.artists["head"], animation.artists["trunk"].get_xydata()
    axis = (shoulder - hip) / np.linalg.norm(shoulder - hip)
    np.testing.assert_allclose(head.center, shoulder + paper_plan.body.r * axis, atol=1e-12)


def test_the_arm_tip_trace_runs_through_a_dense_simulation(paper_plan):
    animation = animation_figure(paper_plan, frames=5)
    assert len(animation.samples) == 4 * TRACE_SAMPLES + 1
    np.testing.assert_allclose(animation.samples[::TRACE_SAMPLES], animation.times)
    animation.draw(4)
    trace = animation.artists["trace"].get_xydata()
    assert len(trace) == 4 * TRACE_SAMPLES + 1
    result = simulate(paper_plan.body, paper_plan.x0, paper_plan, momentum=70.0,
                      t_eval=animation.samples)
    _, once = np.unique(result.t, return_index=True)  # a switching time is sampled twice
    np.testing.assert_allclose(trace, segment_positions(paper_plan.body, result.x[once]).arm_tip,
                               atol=1e-9)
    np.testing.assert_allclose(trace[-1], animation.artists["arm"].get_xydata()[-1], atol=1e-12)


def test_the_gif_and_the_mp4_hold_the_last_frame_and_progress_is_logged(paper_plan, tmp_path,
                                                                         caplog, capsys):
    import imageio_ffmpeg

    with caplog.at_level(logging.INFO, logger="somersault"):
        gif, mp4 = write_animation(paper_plan, tmp_path, frames=8, fps=25, hold=1.0)
    with Image.open(gif) as image:
        assert image.n_frames == 8
        durations = []
        for index in range(image.n_frames):
            image.seek(index)
            durations.append(image.info["duration"])
    assert durations == [40] * 7 + [1000]
    frames, _ = imageio_ffmpeg.count_frames_and_secs(str(mp4))
    assert frames == 8 + 25  # the last frame repeated for one second
    messages = [record.getMessage() for record in caplog.records]
    for expected in ("rendering 8 animation frames", "rendered 2 of 8 frames (25 %)",
                     "rendered 8 of 8 frames (100 %)", "writing animation.gif",
                     "writing animation.mp4"):
        assert expected in messages
    assert capsys.readouterr() == ("", "")  # the library logs, it does not print
    with pytest.raises(InvalidInputError, match="hold must lie in"):
        write_animation(paper_plan, tmp_path, frames=2, hold=-1.0)


@pytest.fixture(scope="module")
def dive():
    flight = Flight(takeoff_velocity=6.0, drop=10.0)  # the default horizontal velocity
    assert flight.horizontal_velocity > 0.0
    planned = plan_dive(Dive(Body.nam2003(), 70.0, 4.0, flight))
    return planned.plan, flight


def test_the_dive_clears_the_platform_and_enters_at_the_water_line(dive):
    plan, flight = dive
    scene = dive_scene(plan, flight, samples=4001)
    left, bottom, edge, top = scene.platform
    x, y = scene.points[..., 0], scene.points[..., 1]
    assert not np.any((x > left) & (x < edge) & (y > bottom) & (y < top))
    assert scene.clearance()[scene.times > 0.1].min() > 0.6  # m: after the push-off, well clear
    lowest = np.argmin(y[0])  # at takeoff: the hands, on the platform at its edge
    assert (x[0, lowest], y[0, lowest]) == (pytest.approx(edge), pytest.approx(top))
    assert y[-1].min() == pytest.approx(scene.water_level, abs=1e-12)  # the entry
    assert bottom == pytest.approx(scene.water_level)
    assert scene.cg[-1, 1] == pytest.approx(-flight.drop)
    assert scene.times[-1] == pytest.approx(flight.flight_time)
    # The body is drawn to scale about the CG on its parabola.
    tips = segment_positions(plan.body, plan.x(scene.times)).leg_tip + flight.cg(scene.times)
    distance = np.linalg.norm(scene.points - tips[:, None, :], axis=-1).min(axis=1)
    assert distance.max() < 1e-6


def test_without_a_horizontal_velocity_the_body_would_pass_through_the_platform(dive, caplog):
    plan, _ = dive
    standing = Flight(takeoff_velocity=6.0, drop=10.0, horizontal_velocity=0.0)
    assert dive_scene(plan, standing, samples=401).intrusion().max() > 1.0
    with caplog.at_level(logging.WARNING, logger="somersault"):
        animation_figure(plan, frames=2, flight=standing)
    assert any("passes through the platform" in record.getMessage() for record in caplog.records)


def test_the_dive_animation_draws_platform_water_and_body_to_scale(dive, caplog):
    plan, flight = dive
    with caplog.at_level(logging.WARNING, logger="somersault"):
        animation = animation_figure(plan, frames=3, flight=flight)
    assert not caplog.records  # no warning: the body clears the platform
    scene = animation.scene
    platform, water = animation.artists["platform"], animation.artists["water"]
    assert platform.get_x() + platform.get_width() == pytest.approx(scene.edge)
    assert platform.get_y() + platform.get_height() == pytest.approx(scene.top)
    assert water.get_y() + water.get_height() == pytest.approx(scene.water_level)
    labels = [t.get_text() for t in animation.artists["legend"].get_texts()]
    assert labels[-3:] == ["platform", "water", "CG parabola"]
    animation.draw(0)
    _, hand = animation.artists["arm"].get_xydata()
    assert hand == pytest.approx((scene.edge, scene.top))
    animation.draw(2)
    _, foot = animation.artists["leg"].get_xydata()
    assert foot[1] == pytest.approx(scene.water_level)


def _check_image(path: Path, minimum_bytes: int = 5000):
    assert path.stat().st_size > minimum_bytes, path
    with Image.open(path) as image:
        image.load()
        assert image.width > 100 and image.height > 100


@pytest.fixture(scope="module")
def reproduced(reproduction):
    """The session's ``somersault reproduce`` run (see tests/conftest.py)."""
    assert reproduction.status == 0, reproduction.err
    return reproduction


@REPRODUCTION
def test_reproduce_writes_every_figure_the_animation_and_the_report(reproduced):
    names = {path.name for path in reproduced.files}
    for stem in ("fig2_regions", "fig3_h_functions", "fig4_phase_portrait", "fig5a_states",
                 "fig5b_inputs", "fig5c_filmstrip"):
        assert {f"{stem}.png", f"{stem}.svg"} <= names
    folder = reproduced.report.parent
    for path in folder.glob("*.png"):
        _check_image(path)
    for path in folder.glob("*.svg"):
        assert ElementTree.parse(path).getroot().tag.endswith("svg")
        assert path.stat().st_size > 10000
    with Image.open(folder / "animation.gif") as gif:
        assert gif.n_frames >= 30
    # imageio-ffmpeg is installed by `make venv`, so the MP4 must be there.
    mp4 = folder / "animation.mp4"
    assert mp4.stat().st_size > 10000 and mp4.read_bytes()[4:8] == b"ftyp"
    assert "DISAGREES" not in reproduced.out


@REPRODUCTION
def test_report_has_the_table_and_the_notes(reproduced):
    text = reproduced.report.read_text()
    assert "| quantity | paper | computed | difference |" in text
    for quantity in ("t1 [s] | 0.0625", "t2 [s] | 0.9628", "T [s] | 1.9256", "q3(T) [rad]"):
        assert quantity in text
    assert "fitted" in text and "ERRATA" not in text
    for section in ("§2", "§3", "§4", "§5"):
        assert f"(docs/paper-notes.md {section})" in text
    assert "ERRATA" not in Path(report_module.__file__).read_text(encoding="utf-8")


@REPRODUCTION
def test_the_report_embeds_every_figure_with_a_caption(reproduced):
    text = reproduced.report.read_text()
    lines = text.splitlines()
    folder = reproduced.report.parent
    for stem in ("fig2_regions", "fig3_h_functions", "fig4_phase_portrait", "fig5a_states",
                 "fig5b_inputs", "fig5c_filmstrip"):
        title, caption = CAPTIONS[stem]
        index = lines.index(f"![{title}]({stem}.png)")
        assert lines[index + 2].startswith(f"*{title.split(':')[0]}.* {caption}")
        assert f"`{stem}.svg`" in lines[index + 2]
    assert "![Animation: the motion about the fixed CG](animation.gif)" in lines
    for target in re.findall(r"!\[[^\]]*\]\(([^)]+)\)", text):  # every image is in the folder
        assert (folder / target).is_file(), target
    assert text.index("## Figures") < text.index("## Notes")


@REPRODUCTION
def test_pngs_are_figsize_times_dpi_and_300_dpi_by_default(reproduced, paper_plan, tmp_path):
    with Image.open(reproduced.report.parent / "fig3_h_functions.png") as image:
        assert image.size == (1920, 1440)  # 6.4 × 4.8 in at 300 dpi
    plots = {"states": plot_states(simulate(paper_plan.body, paper_plan.x0, paper_plan,
                                            momentum=70.0), switching_times=()),
             "filmstrip": plot_filmstrip(paper_plan, frames=4)}
    files = save_figures(plots, tmp_path, formats=("png",), dpi=150)
    for (name, plot), path in zip(plots.items(), files):
        width, height = plot.figure.get_size_inches()
        with Image.open(path) as image:  # whole pixels: within one of figsize × dpi
            assert abs(image.width - width * 150) < 1 and abs(image.height - height * 150) < 1, name


@pytest.mark.parametrize("dpi", [49, 1201, 0, -300, 300.0, True, "300", None])
def test_a_dpi_out_of_range_is_refused_before_anything_is_written(paper_plan, tmp_path, dpi):
    for write in (lambda: write_figures(paper_plan, tmp_path / "figures", dpi=dpi),
                  lambda: reproduce(tmp_path / "reproduce", dpi=dpi, mp4=False)):
        with pytest.raises(InvalidInputError) as caught:
            write()
        assert caught.value.field == "dpi" and caught.value.value is dpi
    assert list(tmp_path.iterdir()) == []


@REPRODUCTION
def test_each_phase_is_logged_and_shown_on_stderr(reproduced):
    messages = reproduced.messages
    # The command shows the library's phases, and nothing else, on stderr.
    assert reproduced.err.splitlines() == [f"somersault: {message}" for message in messages]
    for name in ("fig2_regions", "fig3_h_functions", "fig4_phase_portrait", "fig5a_states",
                 "fig5b_inputs", "fig5c_filmstrip"):
        assert f"drawing {name}" in messages and f"writing {name}.png" in messages
        assert messages.index(f"drawing {name}") < messages.index(f"writing {name}.png")
    for phase in ("rendering 48 animation frames", "rendered 12 of 48 frames (25 %)",
                  "rendered 48 of 48 frames (100 %)", "writing animation.gif",
                  "writing animation.mp4"):
        assert phase in messages
    assert messages[-1] == "writing report.md"  # the report comes last


def test_a_motion_of_another_method_is_compared_with_the_plans_it_is_given(paper_plan,
                                                                           tmp_path):
    pytest.importorskip("casadi")
    fastest = plan(paper_plan.body, paper_plan.x0, paper_plan.target, u_max=paper_plan.u_max,
                   momentum=paper_plan.momentum, method="time-optimal")
    assert sorted(motion_figures(fastest)) == ["filmstrip", "inputs", "states"]
    figures = motion_figures(fastest, others={"two-switch": paper_plan})
    assert sorted(figures) == ["comparison", "filmstrip", "inputs", "states"]
    assert {"time-optimal", "two-switch"} <= set(figures["comparison"].artists)
    assert "time-optimal, as Fig. 5(a)" in figures["states"].ax.get_title()
    # write_figures plans the two-switch motion between the same states to compare with.
    files = write_figures(fastest, tmp_path, formats=("png",), dpi=50)
    assert sorted(path.name for path in files) == ["comparison.png", "filmstrip.png",
                                                   "inputs.png", "states.png"]


def test_plot_and_animate_commands(tmp_path, capsys):
    args = ["--momentum", "-40", "--u-max", "3", "--x0", "0.3", "-0.2", "1.0",
            "--target", "0.1", "0.1", "-2.0", "--out", str(tmp_path)]
    assert main(["plot", *args, "--dpi", "50"]) == 0
    assert len(list(tmp_path.glob("fig*.png"))) == 6
    assert main(["animate", *args, "--no-mp4"]) == 0
    with Image.open(tmp_path / "animation.gif") as gif:
        assert gif.n_frames >= 30
    assert not (tmp_path / "animation.mp4").exists()
    out = capsys.readouterr().out
    assert "animation.gif" in out and "fig4_phase_portrait.png" in out
    assert main(["plot", *args[:-2], "--u-max", "0", "--out", str(tmp_path)]) == 2
    assert "u_max must be > 0" in capsys.readouterr().err


def test_without_matplotlib_the_message_names_the_extra(tmp_path):
    code = ("import sys; sys.modules['matplotlib'] = None; "
            "from somersault.cli import main; sys.exit(main(['reproduce', '--out', sys.argv[1]]))")
    result = subprocess.run([sys.executable, "-c", code, str(tmp_path)], capture_output=True,
                            text=True, check=False)
    assert result.returncode == EXIT_FAILED  # a missing extra
    assert result.stderr.count("\n") == 1 and "'figures' extra" in result.stderr
    assert "Traceback" not in result.stderr


@pytest.mark.parametrize("script", sorted((ROOT / "examples").glob("*.py")), ids=lambda p: p.name)
def test_examples_run(script, tmp_path):
    result = subprocess.run([sys.executable, str(script), str(tmp_path)], capture_output=True,
                            text=True, check=False, cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert list(tmp_path.glob("*.png"))


def test_there_are_examples():
    assert len(list((ROOT / "examples").glob("*.py"))) >= 2


def test_animation_writer_refuses_too_few_frames(paper_plan, tmp_path):
    with pytest.raises(ValueError, match="frames must be >= 2"):
        write_animation(paper_plan, tmp_path, frames=1)


def test_an_output_folder_that_cannot_be_made_is_one_line(tmp_path, capsys):
    blocker = tmp_path / "a file"
    blocker.write_text("")
    for out in (blocker, blocker / "inside"):
        assert main(["reproduce", "--out", str(out), "--no-mp4"]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and "out must be a folder that can be created" in err
