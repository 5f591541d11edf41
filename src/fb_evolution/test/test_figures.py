"""The figures of a run (report) and of a study (study_report) read at a glance: every start in
a colour (and marker) of its own, the same in each figure; legends inside the figure; axes in
words; curves that coincide told apart; "never solved" shown as such; the same image twice."""

import numpy as np
import pytest
from tiny_runs import TINY

from fb_evolution import report, study_report
from fb_evolution.experiment import load_experiment
from fb_evolution.pipeline import Pipeline, atomic_write_npz, write_config
from fb_evolution.study import TrailOutcome
from fb_evolution.styles import FONT_SIZE, PALETTE, PREFERRED, start_styles

SECOND_STUDY = [
    "EMO",
    "ESO",
    "random",
    "EMO-CMA",
    "EMO@source-sparse",
    "ESO@source-sparse",
    "auto-portfolio",
    "auto-probe",
    "auto-racing",
]
"""The starts of the published second study (three pairs of them shared a colour)."""


def assert_inside(fig):
    """Every legend and text of `fig` lies inside the figure (nothing clipped)."""
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    box = fig.bbox
    artists = [*fig.legends, *(ax.get_legend() for ax in fig.axes), *fig.texts]
    for ax in fig.axes:
        artists += [ax.xaxis.label, ax.yaxis.label, ax.title, *ax.texts]
    for artist in artists:
        if artist is None or not artist.get_visible() or not getattr(artist, "get_text", str)():
            continue
        extent = artist.get_window_extent(renderer)
        assert extent.x0 >= box.x0 - 1 and extent.x1 <= box.x1 + 1, artist
        assert extent.y0 >= box.y0 - 1 and extent.y1 <= box.y1 + 1, artist


def test_every_start_has_its_own_colour_and_marker_and_the_papers_keep_theirs():
    styles = start_styles(SECOND_STUDY)
    assert len({s.colour for s in styles.values()}) == len(SECOND_STUDY)
    assert len({s.marker for s in styles.values()}) == len(SECOND_STUDY)
    alone = start_styles(["EMO", "ESO", "random"])
    for start in ("EMO", "ESO", "random", "EMO-CMA"):
        assert styles[start] == start_styles([start])[start]
        assert styles[start].colour == PALETTE[PREFERRED[start]]
    assert {s: alone[s] for s in alone} == {s: styles[s] for s in alone}
    assert start_styles(SECOND_STUDY) == styles  # deterministic
    many = start_styles([f"start-{k}" for k in range(len(PALETTE))])
    assert len({s.colour for s in many.values()}) == len(PALETTE)
    more = start_styles([f"start-{k}" for k in range(3 * len(PALETTE))])
    assert len({(s.colour, s.marker, s.linestyle) for s in more.values()}) == len(more)


def synthetic_study(generations=100):
    rng = np.random.default_rng(3)
    trails = [f"G{k:02d}" for k in range(1, 31)]
    outcomes = {}
    for start in SECOND_STUDY:
        outcomes[start] = {}
        for trail in trails:
            rate = float(rng.choice([0.0, 0.0, 0.2, 0.5, 1.0]))
            first = generations + 1 if rate < 0.5 else float(rng.integers(0, generations))
            outcomes[start][trail] = TrailOutcome(
                trail, start, 10, generations, rate, 100 * rate, 1.0, first, ()
            )
    fixed = {s: o for s, o in outcomes.items() if not s.startswith("auto-")}
    sources = {s: "source-sparse" if "@" in s else "source" for s in fixed}
    measures = {
        t: {
            "structural": {
                src: {"route_length_m": 1.4 + rng.random(), "random_at_least_3": 0.0}
                for src in ("source", "source-sparse")
            },
            "behavioural": {
                s: {"at_least_2": rng.random(), "path_overlap": rng.random()}
                for s in fixed
                if s != "random"
            },
        }
        for t in trails
    }
    return trails, outcomes, fixed, sources, measures


def test_outcomes_legend_inside_the_figure_and_no_two_starts_share_a_colour():
    trails, outcomes, *_ = synthetic_study()
    fig = study_report.outcomes_figure(outcomes, trails, start_styles(SECOND_STUDY))
    assert_inside(fig)
    [legend] = fig.legends
    assert [t.get_text() for t in legend.get_texts()] == SECOND_STUDY
    assert legend.get_texts()[0].get_fontsize() >= FONT_SIZE
    colours = {}
    for container in fig.axes[0].containers:
        colours[container.get_label()] = tuple(container.patches[0].get_facecolor())
    assert len(set(colours.values())) == len(SECOND_STUDY), colours


def test_relatedness_in_words_without_a_constant_column_and_never_solved_marked():
    _, outcomes, fixed, sources, measures = synthetic_study()
    fig = study_report.relatedness_figure(measures, fixed, sources, start_styles(list(outcomes)))
    assert_inside(fig)
    axes = np.array(fig.axes).reshape(2, -1)
    # random_at_least_3 is 0 on every trail: left out, and the figure says so
    assert axes.shape[1] == 3
    title = fig._suptitle.get_text()
    assert "not shown: random genomes reaching >= 3 trail lights (share) is 0 on every" in title
    labels = [ax.get_xlabel() for ax in axes[-1]] + [ax.get_ylabel() for ax in axes[:, 0]]
    assert all(label and "_" not in label for label in labels), labels
    assert "never solved: 101" in axes[0, 0].get_ylabel()
    for ax in axes[0]:
        assert ax.get_yticklabels()[-1].get_text() == "never"
        hollow = [c for c in ax.collections if len(c.get_facecolors()) == 0]
        assert hollow and all(np.allclose(c.get_offsets()[:, 1], 101) for c in hollow)
    # the same colour per start as in the outcomes figure (one style for the whole study)
    styles = start_styles(list(outcomes))
    [legend] = fig.legends
    for handle, text in zip(legend.legend_handles, legend.get_texts(), strict=True):
        colour = handle.get_facecolor()[0][:3]
        assert np.allclose(colour, matplotlib_rgb(styles[text.get_text()].colour)), text


def matplotlib_rgb(colour):
    from matplotlib.colors import to_rgb

    return to_rgb(colour)


@pytest.fixture(scope="module")
def convergence_run(tmp_path_factory):
    """A run directory whose target groups on T1 and T5 are finished (synthetic histories):
    EMO and ESO identical on both tasks (all starts at 1.0, nobody solving on T1), random
    better on T5."""
    run_dir = tmp_path_factory.mktemp("figures") / "run"
    config = load_experiment("smoke", assignments=TINY, seed=5)
    run_dir.mkdir()
    write_config(config, run_dir, {})
    pipeline = Pipeline(config, run_dir, None)
    generations, runs = config.target.generations, config.target.runs
    for group in pipeline.groups:
        if group.stage != "target":
            continue
        best = np.ones((generations, runs, 1))
        solved = np.zeros((generations, runs))
        if group.task == "T5" and group.ancestry == "random":
            best[1:] = 0.6
            solved[1:] = 0.5
        atomic_write_npz(
            pipeline.files.population(group.name), history_best=best, history_solved=solved
        )
    return pipeline


def test_convergence_tells_identical_curves_apart_with_a_legend_in_every_panel(
    convergence_run,
):
    fig = report.convergence_figure(convergence_run)
    assert_inside(fig)
    axes = np.array(fig.axes).reshape(2, -1)
    for ax in axes.ravel():
        legend = ax.get_legend()
        assert legend is not None and legend.get_texts()[0].get_fontsize() >= FONT_SIZE
        assert [t.get_text() for t in legend.get_texts()] == ["EMO", "ESO", "random"]
        lines = ax.get_lines()
        assert len({(line.get_color(), line.get_marker()) for line in lines}) == 3
        assert len({str(line.get_linestyle()) for line in lines}) == 3
    notes = [[t.get_text() for t in ax.texts] for ax in axes.ravel()]
    t1_best, t5_best, t1_solved, t5_solved = notes
    assert t1_best == ["identical: EMO, ESO, random"] and t1_solved == t1_best
    assert t5_best == ["identical: EMO, ESO"] and t5_solved == t5_best
    assert "1: not solved" in axes[0, 0].get_ylabel()


def test_the_figures_are_the_same_image_twice(convergence_run, tmp_path):
    trails, outcomes, fixed, sources, measures = synthetic_study()
    for k in (0, 1):
        report.figure_convergence(convergence_run, tmp_path / f"convergence-{k}.png")
        study_report.figure_outcomes(outcomes, trails, tmp_path / f"outcomes-{k}.png")
        study_report.figure_relatedness(measures, fixed, sources, tmp_path / f"related-{k}.png")
    for name in ("convergence", "outcomes", "related"):
        first = (tmp_path / f"{name}-0.png").read_bytes()
        assert first == (tmp_path / f"{name}-1.png").read_bytes(), name
