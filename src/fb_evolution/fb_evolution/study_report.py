"""The study's analysis and figures, from a study directory (fb_evolution.study's layout).

Needs no ROS and evaluates nothing the experiment has not already decided: the relatedness
measures and the automatic-choice probe are generation-0 evaluations of the ancestors, in-process
with the fast engine (the numbers the simulator nodes give).
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np

from fb_common.files import atomic_write_text
from fb_evolution.choice import choose, probe_sets
from fb_evolution.evaluation import Evaluator
from fb_evolution.fingerprints import run_fingerprints
from fb_evolution.library import AncestorLibrary, AncestorSet, sets_from_run
from fb_evolution.pipeline import (
    LocalEvaluator,
    Pipeline,
    file_sha256,
    load_config_arena,
    load_recorded_config,
)
from fb_evolution.relatedness import trail_measures
from fb_evolution.report import check_run_files
from fb_evolution.study import (
    AUTO_PREFIX,
    StudyDirectory,
    TrailOutcome,
    best_start,
    collect_outcomes,
    correlation_rows,
    load_study_dir,
    ordered_starts,
    paired_tests,
    rule_summary,
    start_label,
    start_summary,
    study_pairs,
    summary_markdown,
    trail_table_markdown,
    write_relatedness_csv,
)
from fb_evolution.styles import FONT_SIZE, StartStyle, start_styles
from fb_sim.arena import Arena


class _NoEvaluation:
    def evaluate(self, task: str, genomes: np.ndarray) -> Any:
        raise RuntimeError("the study report does not evolve")


def fill_library(files: StudyDirectory) -> list[str]:
    """Store every experiment's EMO and ESO ancestor sets in the study's library (once)."""
    with AncestorLibrary(files.library) as library:
        known = set(library.names())
        for run_dir in files.experiments():
            if not (run_dir / "ancestors").exists():
                continue
            # a run's sets all or none (one transaction)
            library.add_all([s for s in sets_from_run(run_dir) if s.name not in known])
        return library.names()


def auto_choice(
    sets: Sequence[AncestorSet],
    trails: list[str],
    outcomes: Mapping[str, Any],
    main_source: str,
    evaluator: Evaluator,
) -> dict[str, Any]:
    """Per trail, the set of `sets` (the study's library) the generation-0 probe picks and the
    seeded start that turned out best; how often they agree (trails where the best seeded
    starts tie are not counted)."""
    start_of = {s.name: start_label(s.ancestry, s.source_task, main_source) for s in sets}
    seeded = [start_of[s.name] for s in sets if start_of[s.name] in outcomes]
    per_trail = {}
    agreed = decided = ties = 0
    picks: dict[str, int] = dict.fromkeys(ordered_starts(seeded), 0)
    for trail in trails:
        probes = probe_sets(sets, trail, evaluator)
        picked = choose(probes)
        best = best_start(outcomes, trail, seeded)
        per_trail[trail] = {
            "picked": picked.name,
            "picked_start": start_of[picked.name],
            "best_start": best,
            "probes": {
                p.name: {"at_least": list(p.at_least), "best_time": p.best_time} for p in probes
            },
        }
        picks[start_of[picked.name]] = picks.get(start_of[picked.name], 0) + 1
        if best is None:
            ties += 1
        else:
            decided += 1
            agreed += start_of[picked.name] == best
    # The baselines: a fixed choice of one start for every trail.
    best_counts = {s: sum(e["best_start"] == s for e in per_trail.values()) for s in picks}
    return {
        "sets": [s.name for s in sets],
        "starts": {s.name: start_of[s.name] for s in sets},
        "decided": decided,
        "agreed": agreed,
        "ties": ties,
        "picks": picks,
        "best_counts": best_counts,
        "per_trail": per_trail,
    }


def save_figure(fig: Any, output: Path) -> Path:
    """Save and close a figure, cropped to everything drawn (no legend or label cut off)."""
    fig.savefig(output, dpi=110, bbox_inches="tight")
    plt.close(fig)
    return output


def _legend_columns(count: int, per_row: int = 5) -> int:
    """Columns of a legend below a figure: rows of at most `per_row` entries, balanced."""
    rows = -(-count // per_row)
    return max(1, -(-count // max(1, rows)))


def outcomes_figure(
    outcomes: Mapping[str, Mapping[str, TrailOutcome]],
    trails: list[str],
    styles: Mapping[str, StartStyle] | None = None,
) -> Any:
    """Per trail and start: share of runs solving (top) and mean final P (bottom); each start
    in its colour (`styles`, default start_styles of the starts), the legend below the panels
    inside the figure."""
    starts = list(outcomes)
    styles = start_styles(starts) if styles is None else styles
    fig, axes = plt.subplots(
        2,
        1,
        figsize=(max(7.0, 0.34 * len(trails) + 2), 6.0),
        sharex=True,
        layout="constrained",
    )
    x = np.arange(len(trails))
    width = 0.8 / max(1, len(starts))
    for k, start in enumerate(starts):
        offset = (k - (len(starts) - 1) / 2) * width
        rate = [outcomes[start][t].success_rate if t in outcomes[start] else np.nan for t in trails]
        p = [outcomes[start][t].mean_P if t in outcomes[start] else np.nan for t in trails]
        colour = styles[start].colour
        axes[0].bar(x + offset, rate, width, color=colour, label=start)
        axes[1].bar(x + offset, p, width, color=colour)
    axes[0].set_ylabel("runs solving (share)")
    axes[0].set_ylim(0, 1.05)
    axes[1].set_ylabel("final P, % of the population\n(mean over runs)")
    axes[1].set_ylim(0, 102)
    axes[1].set_xticks(x, trails, rotation=90, fontsize=7)
    axes[1].set_xlabel("trail")
    axes[0].set_title("per-trail outcome of each start", fontsize=10)
    fig.legend(
        *axes[0].get_legend_handles_labels(),
        loc="outside lower center",
        ncol=_legend_columns(len(starts)),
        fontsize=FONT_SIZE,
        title="start",
        title_fontsize=FONT_SIZE,
        frameon=False,
    )
    return fig


def figure_outcomes(
    outcomes: Mapping[str, Mapping[str, TrailOutcome]],
    trails: list[str],
    output: Path,
    styles: Mapping[str, StartStyle] | None = None,
) -> Path:
    """outcomes_figure saved at `output`."""
    return save_figure(outcomes_figure(outcomes, trails, styles), output)


FIGURE_MEASURES = ("route_length_m", "random_at_least_3", "at_least_2", "path_overlap")
MEASURE_LABELS = {
    "light_to_source_m": "trail lights' distance to the\nnearest source light, m (mean)",
    "route_overlap": "trail route near the source\ntask's routes (share)",
    "route_length_m": "trail's shortest route, m",
    "random_at_least_3": "random genomes reaching\n>= 3 trail lights (share)",
    "at_least_1": "ancestors reaching >= 1\ntrail light at generation 0 (share)",
    "at_least_2": "ancestors reaching >= 2\ntrail lights at generation 0 (share)",
    "at_least_3": "ancestors reaching >= 3\ntrail lights at generation 0 (share)",
    "at_least_4": "ancestors reaching all 4\ntrail lights at generation 0 (share)",
    "path_overlap": "trail route near the ancestors'\nsource paths (share, mean)",
}
"""The relatedness measures (fb_evolution.relatedness) in words, with units, for axes."""


def _measure_points(
    measures: Mapping[str, Any],
    outcomes: Mapping[str, Mapping[str, TrailOutcome]],
    sources: Mapping[str, str],
    measure: str,
) -> dict[str, dict[str, float]]:
    """start -> trail -> the measure's value (random starts: structural measures only)."""
    points: dict[str, dict[str, float]] = {}
    for start, per_trail in outcomes.items():
        values = {
            t: {
                **measures[t]["structural"][sources[start]],
                **measures[t]["behavioural"].get(start, {}),
            }.get(measure)
            for t in per_trail
            if t in measures
        }
        found = {t: float(v) for t, v in values.items() if v is not None}
        if found:
            points[start] = found
    return points


def relatedness_figure(
    measures: Mapping[str, Any],
    outcomes: Mapping[str, Mapping[str, TrailOutcome]],
    sources: Mapping[str, str],
    styles: Mapping[str, StartStyle] | None = None,
) -> Any:
    """Scatter of relatedness measures (columns) against convergence (rows), one dot per trail
    and start in the start's colour and marker. A measure with one value on every trail (it
    tells nothing) is left out and the figure says so; the first solver of a start that never
    solved a trail is drawn on the line "never solved" at generations + 1 (the median over runs
    that count never-solving runs so), hollow."""
    starts = list(outcomes)
    styles = start_styles(starts) if styles is None else styles
    points = {m: _measure_points(measures, outcomes, sources, m) for m in FIGURE_MEASURES}
    shown, constant = [], []
    for measure in FIGURE_MEASURES:
        values = [v for per_trail in points[measure].values() for v in per_trail.values()]
        if values and np.ptp(values) == 0:
            constant.append((measure, values[0]))
        elif values:
            shown.append(measure)
    generations = max((o.generations for per in outcomes.values() for o in per.values()), default=0)
    never = generations + 1
    outcome_rows = (
        (
            "first_solver_generation",
            f"first solver, generation\n(median over runs; never solved: {never})",
        ),
        ("final_P", "final P, % of the population\n(mean over runs)"),
    )
    columns = max(1, len(shown))
    fig, axes = plt.subplots(
        len(outcome_rows),
        columns,
        figsize=(max(3.3 * columns, 6.0), 6.4),
        squeeze=False,
        layout="constrained",
    )
    handles: dict[str, Any] = {}
    for column, measure in enumerate(shown):
        for row, (outcome, label) in enumerate(outcome_rows):
            ax = axes[row, column]
            for start, per_trail in points[measure].items():
                style = styles[start]
                xs = np.array(list(per_trail.values()))
                ys = np.array([getattr(outcomes[start][t], outcome) for t in per_trail])
                censored = np.array(
                    [
                        outcome == "first_solver_generation"
                        and outcomes[start][t].first_solver_generation
                        > outcomes[start][t].generations
                        for t in per_trail
                    ],
                    dtype=bool,
                )
                handles[start] = ax.scatter(
                    xs[~censored],
                    ys[~censored],
                    s=18,
                    alpha=0.75,
                    color=style.colour,
                    marker=style.marker,
                    label=start,
                )
                if censored.any():
                    ax.scatter(
                        xs[censored],
                        np.full(int(censored.sum()), never),
                        s=18,
                        alpha=0.75,
                        facecolors="none",
                        edgecolors=style.colour,
                        marker=style.marker,
                    )
            if outcome == "first_solver_generation" and generations:
                # "never solved" is a line and a tick of its own, not a generation
                ax.axhline(never, color="#888888", linestyle=":", linewidth=1.0, zorder=0)
                ax.set_ylim(-0.04 * never, never * 1.06)
                ticks = [t for t in ax.get_yticks() if 0 <= t <= 0.92 * never]
                ax.set_yticks([*ticks, never], [f"{t:g}" for t in ticks] + ["never"])
            if row == len(outcome_rows) - 1:
                ax.set_xlabel(MEASURE_LABELS.get(measure, measure), fontsize=9)
            if column == 0:
                ax.set_ylabel(label, fontsize=9)
    if not shown:
        for ax in axes.ravel():
            ax.axis("off")
    notes = [
        f"not shown: {MEASURE_LABELS.get(m, m).replace(chr(10), ' ')} is {v:g} on every trail"
        for m, v in constant
    ]
    if not shown:
        notes.append("no relatedness measure varies across these trails")
    fig.suptitle(
        "\n".join(
            [
                "relatedness of each trail vs convergence (one dot per trail and start; "
                "hollow: never solved in most runs)",
                *notes,
            ]
        ),
        fontsize=10,
    )
    if handles:
        fig.legend(
            list(handles.values()),
            list(handles),
            loc="outside lower center",
            ncol=_legend_columns(len(handles)),
            fontsize=FONT_SIZE,
            title="start",
            title_fontsize=FONT_SIZE,
            frameon=False,
        )
    return fig


def figure_relatedness(
    measures: Mapping[str, Any],
    outcomes: Mapping[str, Mapping[str, TrailOutcome]],
    sources: Mapping[str, str],
    output: Path,
    styles: Mapping[str, StartStyle] | None = None,
) -> Path:
    """relatedness_figure saved at `output`."""
    return save_figure(relatedness_figure(measures, outcomes, sources, styles), output)


def random_reach(arena: Arena) -> dict[str, float]:
    """Per trail of a generated family, the share of the acceptance test's random genomes that
    reached >= 3 lights (recorded in the file's `generator` mapping); {} for other arenas."""
    trails = (arena.generator or {}).get("trails", {})
    out = {}
    for trail, entry in trails.items():
        bootstrap = entry.get("acceptance", {}).get("bootstrap", {})
        counts, genomes = bootstrap.get("at_least_counts"), bootstrap.get("genomes")
        if counts and genomes:
            out[trail] = counts[2] / genomes
    return out


def analyse_study(root: Path) -> dict[str, Any]:
    """Write trails/*.md, relatedness.csv, figures/, summary.json and summary.md in the study
    directory from its finished (or partly finished) experiments; returns the summary."""
    files = StudyDirectory(root)
    study = load_study_dir(root)
    pipelines = [
        Pipeline(load_recorded_config(d), d, _NoEvaluation())
        for d in files.experiments()
        if (d / "config.yaml").exists()
    ]
    for run_dir in [*files.experiments(), *map(files.auto_experiment, study.auto_rules)]:
        check_run_files(run_dir)  # a damaged file: one line naming it
    if not pipelines:
        raise ValueError(f"{root}: no experiment has started yet; nothing to analyse")
    for pipeline in pipelines:
        pipeline.rebuild_results()  # a finished group's lost results file, from its population
    main = pipelines[0]
    main_source = main.config.source.task
    arena = load_config_arena(main.config)
    outcomes: dict[str, dict[str, TrailOutcome]] = {}
    times: dict[str, dict[str, list[np.ndarray]]] = {}
    sources: dict[str, str] = {}
    for pipeline in pipelines:
        collect_outcomes(pipeline, main_source, into=outcomes)
        source = pipeline.config.source.task
        for ancestry, per_task in pipeline.final_target_times().items():
            label = start_label(ancestry, source, main_source)
            times[label] = per_task
            sources[label] = main_source if ancestry == "random" else source
    rule_choices: dict[str, dict[str, Any]] = {}
    for rule in study.auto_rules:
        run_dir = files.auto_experiment(rule)
        if not (run_dir / "config.yaml").exists():
            continue
        pipeline = Pipeline(load_recorded_config(run_dir), run_dir, _NoEvaluation())
        pipeline.rebuild_results()
        label = f"{AUTO_PREFIX}{rule}"
        collect_outcomes(pipeline, main_source, into=outcomes, label=label)
        times[label] = pipeline.final_target_times().get("auto", {})
        rule_choices[rule] = {
            t: json.loads(pipeline.files.auto_choice(t).read_text())
            for t in pipeline.config.target.tasks
            if pipeline.files.auto_choice(t).exists()
        }
    outcomes = {s: outcomes[s] for s in ordered_starts(list(outcomes))}
    fixed_outcomes = {s: o for s, o in outcomes.items() if not s.startswith(AUTO_PREFIX)}
    trails = [t for t in main.config.target.tasks if any(t in o for o in outcomes.values())]
    if not trails:
        raise ValueError(f"{root}: no trail has finished yet; nothing to analyse")
    for trail in trails:
        atomic_write_text(files.trail_table(trail), trail_table_markdown(times, trail, outcomes))
    summary: dict[str, Any] = {
        "trails": len(trails),
        "seed": study.seed,
        "provenance": json.loads(files.provenance.read_text()) if files.provenance.exists() else {},
        "family": {
            "name": arena.name,
            "file": str(files.family),
            "sha256": file_sha256(files.family),
            "generator_seed": study.family.seed,
            "source_task": main_source,
            "source_tasks": list(arena.source_task_names),
        },
        "experiments": {p.files.root.name: p.config.to_dict() for p in pipelines},
        # per experiment directory (the rules' too): its ancestor sets' and final populations'
        # sha256 (fb_evolution.fingerprints; `verify` re-runs a directory's groups)
        "fingerprints": {
            d.name: run_fingerprints(d)
            for d in [*files.experiments(), *map(files.auto_experiment, study.auto_rules)]
            if (d / "config.yaml").exists()
        },
        "starts": {s: start_summary(o) for s, o in outcomes.items()},
        "paired_tests": paired_tests(outcomes, study_pairs(list(outcomes))),
        "per_trail": {
            t: {s: outcomes[s][t].__dict__ for s in outcomes if t in outcomes[s]} for t in trails
        },
    }
    library_sets: list[AncestorSet] = []
    if any((d / "ancestors").exists() for d in files.experiments()):
        fill_library(files)
        with AncestorLibrary(files.library, create=False, readonly=True) as library:
            library_sets = library.load_all()
    labels = {s.name: start_label(s.ancestry, s.source_task, main_source) for s in library_sets}
    sets = [
        (labels[s.name], s.source_task, s.X) for s in library_sets if labels[s.name] in outcomes
    ]
    if sets:
        summary["auto_choice"] = auto_choice(
            library_sets, trails, fixed_outcomes, main_source, LocalEvaluator(arena)
        )
    else:
        summary["auto_choice"] = {
            "sets": [],
            "starts": {},
            "decided": 0,
            "agreed": 0,
            "ties": 0,
            "picks": {},
            "per_trail": {},
        }
    used_sources = sorted(set(sources.values()))
    measures = trail_measures(arena, trails, used_sources, sets, study.radius)
    for trail, share in random_reach(arena).items():
        if trail in measures:
            for per_source in measures[trail]["structural"].values():
                per_source["random_at_least_3"] = share
    summary["relatedness"] = measures
    fixed = [labels[s.name] for s in library_sets if labels[s.name] in outcomes]
    summary["auto_rules"] = [
        rule_summary(rule, outcomes, rule_choices.get(rule, {}), labels, fixed)
        for rule in study.auto_rules
    ]
    summary["correlations"] = correlation_rows(measures, fixed_outcomes, sources)
    write_relatedness_csv(files.relatedness_csv, measures, fixed_outcomes, sources)
    files.figures.mkdir(parents=True, exist_ok=True)
    styles = start_styles(list(outcomes))  # each start drawn alike in every figure
    made = [figure_outcomes(outcomes, trails, files.figures / "outcomes.png", styles)]
    if sets:
        made.append(
            figure_relatedness(
                measures, fixed_outcomes, sources, files.figures / "relatedness.png", styles
            )
        )
    summary["figures"] = [str(p.relative_to(files.root)) for p in made]
    atomic_write_text(files.summary_json, json.dumps(summary, indent=1, default=_plain))
    atomic_write_text(files.summary_md, summary_markdown(summary))
    return summary


def _plain(value: Any) -> Any:
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, tuple):
        return list(value)
    raise TypeError(f"not JSON serialisable: {type(value).__name__}")


__all__ = ["analyse_study", "auto_choice", "figure_outcomes", "figure_relatedness", "fill_library"]
