"""`report RUN_DIR`: Table 2, the rank tests and the figures, rebuilt from a run directory.

Written by `evolve` at the end of a run, and again by `report` at any time (also on a partial
run: whatever groups are finished are reported). Needs no ROS: paths are recomputed with the
batched engine, which is the trajectory the recorded bags hold.
"""

from __future__ import annotations

import json
import sys
import zipfile
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np
import numpy.typing as npt

from fb_common.cli import RUNTIME_ERROR, USAGE_ERROR, OneLineParser, report_error, user_command
from fb_common.config import ConfigError
from fb_common.files import atomic_write_text
from fb_evolution.ancestors import union_fronts
from fb_evolution.experiment import load_run_config
from fb_evolution.fingerprints import run_fingerprints
from fb_evolution.ownership import DirectoryInUse, own
from fb_evolution.pipeline import (
    OBJECTIVES,
    Pipeline,
    load_config_arena,
    load_recorded_config,
    reported_objectives,
)
from fb_evolution.stats import (
    format_table2_markdown,
    rank_test_rows,
    summarise_task,
    table2_rows,
    write_table2_csv,
)
from fb_evolution.styles import FONT_SIZE, StartStyle, start_styles
from fb_sim.arena import Arena
from fb_sim.draw import draw_arena, draw_paths
from fb_sim.engine import evaluate_genomes

ANCESTRY_ORDER = ("EMO", "ESO", "EMO-CMA", "auto", "random")
ANCESTRY_STYLES = start_styles(ANCESTRY_ORDER)
"""Each ancestry's colour, marker and line style, the same in every figure of every run
(fb_evolution.styles)."""
RANK_TEST_PAIRS = (
    ("EMO", "ESO"),
    ("EMO", "random"),
    ("ESO", "random"),
    ("auto", "random"),
    ("auto", "EMO"),
    ("auto", "ESO"),
    ("EMO-CMA", "EMO"),
    ("EMO-CMA", "ESO"),
    ("EMO-CMA", "random"),
)
SEEDED = ("EMO", "ESO", "EMO-CMA")
"""The run's own ancestor sets (ancestors/<ancestry>.npz), EMO-CMA only with mo-cma-es."""


class _NoEvaluation:
    def evaluate(self, task: str, genomes: np.ndarray) -> Any:
        raise RuntimeError("report does not evaluate")


def ancestor_light_shares(arena: Arena, pipeline: Pipeline) -> dict[str, dict[str, list[float]]]:
    """ancestry -> task -> share of the ancestors reaching >= 1, 2, 3, 4 trail lights (gen 0).
    "auto": per task the library set chosen for it (ancestors/auto-<task>.npz), on that task."""
    shares: dict[str, dict[str, list[float]]] = {}

    def add(ancestry: str, task: str, path: Path) -> None:
        with np.load(path) as data:
            X = np.array(data["X"])
        reached = evaluate_genomes(arena, task, X).lights_reached
        shares.setdefault(ancestry, {})[task] = [float(np.mean(reached >= k)) for k in (1, 2, 3, 4)]

    for ancestry in SEEDED:
        path = pipeline.files.ancestors(ancestry)
        if path.exists():
            for task in pipeline.config.target.tasks:
                add(ancestry, task, path)
    if "auto" in pipeline.config.target.ancestries:
        for task in pipeline.config.target.tasks:
            path = pipeline.files.auto_ancestors(task)
            if path.exists():
                add("auto", task, path)
    return shares


def auto_choices(pipeline: Pipeline) -> dict[str, dict[str, Any]]:
    """task -> the library probe and choice of its `auto` group (ancestors/auto-<task>.json)."""
    choices = {}
    if "auto" in pipeline.config.target.ancestries:
        for task in pipeline.config.target.tasks:
            path = pipeline.files.auto_choice(task)
            if path.exists():
                choices[task] = json.loads(path.read_text())
    return choices


def auto_markdown(choices: dict[str, dict[str, Any]]) -> str:
    """The `auto` seeds per task: the chosen library set and every probe's figures."""
    lines = [
        "Ancestry auto: per task the ancestor-library set with the most genomes reaching the "
        "most trail lights at generation 0 (then the best time); shares of the set "
        "reaching >= 1..4 lights.",
        "",
        "| task | set | chosen | n | >= 1 | >= 2 | >= 3 | >= 4 | best time |",
        "|---|---|---|---:|---:|---:|---:|---:|---:|",
    ]
    for task, choice in choices.items():
        for probe in choice["probes"]:
            mark = "**yes**" if probe["name"] == choice["chosen"] else ""
            lines.append(
                f"| {task} | {probe['name']} | {mark} | {probe['size']} | "
                + " | ".join(f"{v:.3f}" for v in probe["at_least"])
                + f" | {probe['best_time']:.3f} |"
            )
    return "\n".join(lines)


def figure_best_paths(arena: Arena, pipeline: Pipeline, output: Path) -> Path | None:
    best = pipeline.best_genomes()
    if not best:
        return None
    tasks = list(dict.fromkeys(group.task for group, _, _ in best))
    columns = min(3, len(tasks))
    rows = -(-len(tasks) // columns)
    fig, axes = plt.subplots(rows, columns, figsize=(4.2 * columns, 4.2 * rows), squeeze=False)
    for ax, task in zip(axes.ravel(), tasks, strict=False):
        draw_arena(ax, arena, task)
        for group, genome, time in best:
            if group.task != task:
                continue
            path = evaluate_genomes(
                arena, task, genome[np.newaxis], record_trajectories=True
            ).trajectories
            assert path is not None  # asked for by record_trajectories
            solved = f"{time:.2f}" if time < 1.0 else "not solved"
            draw_paths(
                ax,
                path,
                colours=[ANCESTRY_STYLES[group.ancestry].colour],
                labels=[f"{group.ancestry}: {solved}"],
            )
        # Below the panel, so the legend hides no light.
        ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, 0.0), ncol=3, frameon=False)
        ax.set_title(f"{task}: best path per ancestry", fontsize=10)
    for ax in axes.ravel()[len(tasks) :]:
        ax.axis("off")
    fig.tight_layout()
    return save_figure(fig, output)


def convergence_figure(pipeline: Pipeline) -> Any:
    """The target stage's convergence per task (columns): the best target time, median over
    runs (top), and the share of the population solving, mean over runs (bottom), one curve per
    ancestry in its style (ANCESTRY_STYLES). Curves that coincide stay visible (line styles,
    markers staggered along each curve) and a note in the panel names them. None before any
    target group has finished."""
    groups = [g for g in pipeline.groups if g.stage == "target" and pipeline.done(g)]
    if not groups:
        return None
    tasks = list(dict.fromkeys(g.task for g in groups))
    fig, axes = plt.subplots(
        2,
        len(tasks),
        figsize=(max(3.4 * len(tasks), 5.0), 6.2),
        squeeze=False,
        sharex=True,
        layout="constrained",
    )
    for column, task in enumerate(tasks):
        in_task = sorted(
            (g for g in groups if g.task == task), key=lambda g: ANCESTRY_ORDER.index(g.ancestry)
        )
        curves: list[dict[str, np.ndarray]] = [{}, {}]
        for k, group in enumerate(in_task):
            with np.load(pipeline.files.population(group.name)) as data:
                best = np.array(data["history_best"])[..., 0]  # (generations, runs)
                solved = np.array(data["history_solved"])
            curves[0][group.ancestry] = np.median(best, axis=1)
            curves[1][group.ancestry] = 100 * solved.mean(axis=1)
            generations = np.arange(1, best.shape[0] + 1)
            every = max(1, len(generations) // 6)
            marks = (min(len(generations) - 1, k * every // max(1, len(in_task))), every)
            for row in (0, 1):
                _curve(
                    axes[row, column],
                    generations,
                    curves[row][group.ancestry],
                    ANCESTRY_STYLES[group.ancestry],
                    group.ancestry,
                    marks,
                )
        for row in (0, 1):
            ax = axes[row, column]
            note = _identical_note(curves[row])
            if note:
                ax.text(
                    0.03,
                    0.5,
                    note,
                    transform=ax.transAxes,
                    fontsize=FONT_SIZE,
                    va="center",
                    bbox={"facecolor": "white", "edgecolor": "#999999", "alpha": 0.9},
                )
            ax.legend(fontsize=FONT_SIZE, loc="best", framealpha=0.85)
        axes[0, column].set_title(task, fontsize=10)
        axes[0, column].set_ylim(0, 1.08)
        axes[1, column].set_ylim(-3, 103)
        axes[1, column].set_xlabel("generation")
    axes[0, 0].set_ylabel("best target time, median over runs\n(normalised; 1: not solved)")
    axes[1, 0].set_ylabel("population solving, %\n(mean over runs)")
    return fig


def _curve(
    ax: Any,
    x: np.ndarray,
    y: np.ndarray,
    style: StartStyle,
    label: str,
    marks: tuple[int, int],
) -> None:
    ax.plot(
        x,
        y,
        color=style.colour,
        linestyle=style.linestyle,
        marker=style.marker,
        markevery=marks,
        markersize=5,
        linewidth=1.6,
        label=label,
    )


def _identical_note(curves: dict[str, np.ndarray]) -> str:
    """`identical: EMO, ESO, random` for every set of two or more curves with the same values
    (drawn on top of each other), one set a line; "" if none."""
    sets: list[list[str]] = []
    for name, values in curves.items():
        for same in sets:
            if np.array_equal(curves[same[0]], values):
                same.append(name)
                break
        else:
            sets.append([name])
    return "\n".join(f"identical: {', '.join(s)}" for s in sets if len(s) > 1)


def save_figure(fig: Any, output: Path) -> Path:
    """Save and close a figure: cropped to everything drawn (bbox_inches="tight": no legend
    or label is cut off), at the reports' resolution."""
    fig.savefig(output, dpi=110, bbox_inches="tight")
    plt.close(fig)
    return output


def figure_convergence(pipeline: Pipeline, output: Path) -> Path | None:
    fig = convergence_figure(pipeline)
    return None if fig is None else save_figure(fig, output)


def figure_source_fronts(pipeline: Pipeline, output: Path) -> Path | None:
    emo = pipeline.files.population("source-EMO")
    if not emo.exists():
        return None
    with np.load(emo) as data:
        F = np.array(data["F"])  # (runs, n, 2): F1, F2 in the paper's sign
    fig, ax = plt.subplots(figsize=(5.5, 4.2))
    for run, f in enumerate(F):
        ax.scatter(
            f[:, 0],
            f[:, 1],
            s=9,
            alpha=0.6,
            label="EMO final populations" if run == 0 else None,
            color=ANCESTRY_STYLES["EMO"].colour,
        )
    for ancestry, marker in (("EMO", "x"), ("ESO", "+")):
        path = pipeline.files.ancestors(ancestry)
        if ancestry == "EMO" and path.exists():
            with np.load(path) as data:
                a = np.array(data["F"])
            ax.scatter(
                a[:, 0], a[:, 1], s=22, marker=marker, color="black", label=f"{ancestry} ancestors"
            )
    cma = pipeline.files.population("source-EMO-CMA")
    if cma.exists():
        with np.load(cma) as data:
            f = np.array(data["F"]).reshape(-1, 2)
        ax.scatter(
            f[:, 0],
            f[:, 1],
            s=9,
            alpha=0.6,
            label="EMO-CMA final populations",
            color=ANCESTRY_STYLES["EMO-CMA"].colour,
        )
        path = pipeline.files.ancestors("EMO-CMA")
        if path.exists():
            with np.load(path) as data:
                a = np.array(data["F"])
            ax.scatter(a[:, 0], a[:, 1], s=22, marker="1", color="black", label="EMO-CMA ancestors")
    eso = pipeline.files.population("source-ESO")
    if eso.exists():
        with np.load(eso) as data:
            f2 = np.array(data["F"])[..., 0].ravel()
        ax.scatter(
            np.zeros_like(f2),
            f2,
            s=14,
            marker="_",
            color=ANCESTRY_STYLES["ESO"].colour,
            label="ESO final F2 (no F1)",
        )
    ax.set_xlabel("F1 obstacle avoidance")
    ax.set_ylabel("F2 light reaching")
    ax.set_title("source stage: final populations", fontsize=10)
    ax.legend(fontsize=7)
    fig.tight_layout()
    return save_figure(fig, output)


PAPER_TASKS = ("T1", "T2", "T3", "T4", "T5", "T6")


def paper_table2() -> dict[str, dict[str, list[float | None]]]:
    """The paper's Table 2 as printed (config/paper_table2.yaml)."""
    from importlib import resources

    import yaml

    text = (resources.files("fb_evolution") / "config" / "paper_table2.yaml").read_text()
    table: dict[str, dict[str, list[float | None]]] = yaml.safe_load(text)
    return table


def comparison_markdown(times: dict[str, dict[str, list[npt.NDArray[np.float64]]]]) -> str:
    """Our P, M, B beside the paper's, per ancestry and task (rows 'paper' and 'ours')."""
    paper = paper_table2()
    tasks = [t for t in PAPER_TASKS if any(t in v for v in times.values())]
    lines = [
        "| ancestry | row | source | " + " | ".join(tasks) + " |",
        "|---|---|---|" + "---:|" * len(tasks),
    ]

    def cell(value: float | None, row: str) -> str:
        if value is None:
            return "–"
        return f"{value:.3g}" if row == "P" else f"{value:.2f}"

    for ancestry in ANCESTRY_ORDER:
        if ancestry not in times:
            continue
        summaries = {t: summarise_task(times[ancestry][t]) for t in tasks if t in times[ancestry]}
        for row in ("P", "M", "B"):
            if ancestry in paper:
                values = [paper[ancestry][row][PAPER_TASKS.index(t)] for t in tasks]
                lines.append(
                    f"| {ancestry} | {row} | paper | "
                    + " | ".join(cell(v, row) for v in values)
                    + " |"
                )
            ours = []
            for t in tasks:
                s = summaries.get(t)
                value = None if s is None else getattr(s, row)
                if row == "B" and s is not None and not s.solved:
                    value = None
                ours.append(cell(value, row))
            lines.append(f"| {ancestry} | {row} | ours | " + " | ".join(ours) + " |")
    return "\n".join(lines)


def ancestor_set_sizes(pipeline: Pipeline) -> dict[str, Any]:
    """The rules and sizes behind the ancestor sets: the tie rule, source.ancestors, each set's
    size, the union of the EMO run fronts and its non-dominated set (how many of the EMO
    ancestors are dominated in that union: 0 under the paper's rule). Empty before the sets."""
    config = pipeline.config
    out: dict[str, Any] = {
        "ties": config.nsga2.ties,
        "tournament": config.nsga2.tournament,
        "rule": config.source.ancestors,
        "target_population": pipeline.target_population(),
    }
    emo = pipeline.files.ancestors("EMO")
    if not emo.exists():
        return {}
    with np.load(emo) as data:
        out["EMO"] = int(data["X"].shape[0])
        if "nondominated" in data.files:
            out["union_fronts"] = int(data["union_fronts"])
            out["nondominated"] = int(data["nondominated"])
    if "nondominated" not in out:  # a run made before the sizes were recorded: count them now
        with np.load(pipeline.files.population("source-EMO")) as data:
            X, F = np.array(data["X"]), np.array(data["F"])
        sizes = union_fronts(list(X), [reported_objectives(f, OBJECTIVES["EMO"]) for f in F])
        out["union_fronts"], out["nondominated"] = sizes.union, sizes.nondominated
    out["EMO_dominated"] = out["EMO"] - min(out["EMO"], out["nondominated"])
    eso = pipeline.files.ancestors("ESO")
    if eso.exists():
        with np.load(eso) as data:
            out["ESO"] = int(data["X"].shape[0])
    cma = pipeline.files.ancestors("EMO-CMA")
    if cma.exists():  # the MO-CMA-ES set: its size, its fronts' union, non-dominated set, cut
        with np.load(cma) as data:
            out["EMO-CMA"] = int(data["X"].shape[0])
            out["EMO-CMA_union_fronts"] = int(data["union_fronts"])
            out["EMO-CMA_nondominated"] = int(data["nondominated"])
            out["EMO-CMA_cut_to"] = int(data["cut_to"])
    return out


def evaluated_P(pipeline: Pipeline) -> dict[str, dict[str, float | None]]:
    """ancestry -> task -> P's second reading, the % of the last generation's evaluated genomes
    that solve, pooled over the runs (results/<group>.json's evaluated_solved_fraction_per_run;
    None for a group whose results predate it). The first reading, the final population's
    share, is Table 2's P row (docs/DESIGN.md: the two readings of P)."""
    out: dict[str, dict[str, float | None]] = {}
    for group in pipeline.groups:
        if group.stage != "target" or not pipeline.done(group):
            continue
        result = json.loads(pipeline.files.results(group.name).read_text())
        shares = result.get("evaluated_solved_fraction_per_run")
        out.setdefault(group.ancestry, {})[group.task] = (
            None if shares is None else 100.0 * float(np.mean(shares))
        )
    return out


def with_evaluated_P(
    rows: list[dict[str, Any]], evaluated: dict[str, dict[str, float | None]]
) -> list[dict[str, Any]]:
    """Table 2's rows with a row P_evaluated (`evaluated_P`) after each ancestry's paper rows
    (P, M, B), before the spread rows."""
    out: list[dict[str, Any]] = []
    for row in rows:
        out.append(row)
        if row["row"] == "B":
            shares = evaluated.get(str(row["ancestry"]), {})
            out.append(
                {
                    "ancestry": row["ancestry"],
                    "row": "P_evaluated",
                    **{t: shares.get(t) for t in row if t not in ("ancestry", "row")},
                }
            )
    return out


class RunFileError(ValueError):
    """A file of a run directory that cannot be read (corrupt or truncated); names the file."""


RUN_FILES = ("populations/*.npz", "ancestors/*.npz", "results/*.json")
"""The files of a run directory that the reports read (pipeline.RunDirectory's layout)."""


def check_run_files(run_dir: Path) -> None:
    """Every file of RUN_FILES in `run_dir` reads whole (each array of an .npz, each JSON
    document); RunFileError naming the first that does not (numpy's own message for a damaged
    .npz speaks of pickled data, and names no file)."""
    for pattern in RUN_FILES:
        for path in sorted(Path(run_dir).glob(pattern)):
            try:
                if path.suffix == ".npz":
                    with np.load(path) as data:
                        for key in data.files:
                            data[key]
                else:
                    json.loads(path.read_text())
            except (ValueError, zipfile.BadZipFile, EOFError, KeyError) as error:
                if path.suffix == ".json":
                    problem = f"not valid JSON ({error})"
                elif "pickle" in str(error):  # numpy's reading of bytes that are no archive
                    problem = "not an .npz archive"
                else:
                    problem = f"a damaged .npz archive ({error})"
                raise RunFileError(
                    f"{path}: cannot be read: {problem}; the file is corrupt or truncated "
                    f"(restore it from a copy, or start the run again)"
                ) from error


REPORT_FILES = ("table2.md", "table2.csv", "comparison.md", "rank_tests.md")
"""What write_report makes once a target group has finished (summary.json always)."""


def write_report(run_dir: Path, written: list[str] | None = None) -> dict[str, Any]:
    """Write table2.csv, table2.md, comparison.md, rank_tests.md (once a target group has
    finished), summary.json and figures/ in `run_dir`; `written`, if given, gets the names of
    the files written (relative to `run_dir`). RunFileError for a damaged run file."""
    run_dir = Path(run_dir)
    config = load_recorded_config(run_dir)
    check_run_files(run_dir)
    made_files: list[str] = [] if written is None else written
    pipeline = Pipeline(config, run_dir, _NoEvaluation())
    pipeline.rebuild_results()  # a finished group's lost results file, from its population
    arena = load_config_arena(config)
    times = pipeline.final_target_times()
    summary: dict[str, Any] = {"seed": config.seed, "arena_sha256": arena.sha256}
    provenance = run_dir / "provenance.json"
    if provenance.exists():
        summary["provenance"] = json.loads(provenance.read_text())
    if times:
        tasks = [t for t in config.target.tasks if any(t in v for v in times.values())]
        evaluated = evaluated_P(pipeline)
        rows = with_evaluated_P(table2_rows(times, tasks), evaluated)
        write_table2_csv(rows, run_dir / "table2.csv")
        table = format_table2_markdown(rows)
        choices = auto_choices(pipeline)
        atomic_write_text(
            run_dir / "table2.md",
            f"# Table 2 of run {run_dir.name}\n\n"
            "P: % of the final population solving the task (pooled over runs); "
            "P_evaluated: % of the last generation's evaluated genomes (its offspring) solving, "
            "pooled over runs (the paper's P read the other way; docs/DESIGN.md); "
            "M: median normalised time to the last light (failures count 1); "
            "B: best time. Spread rows: per-run P.\n\n"
            + table
            + "\n"
            + (f"\n{auto_markdown(choices)}\n" if choices else ""),
        )
        atomic_write_text(
            run_dir / "comparison.md",
            "# Our Table 2 beside the paper's\n\n" + comparison_markdown(times) + "\n",
        )
        tests = rank_test_rows(times, pairs=RANK_TEST_PAIRS)
        lines = [
            "| task | a | b | metric | median a | median b | U | p | effect |",
            "|---|---|---|---|---|---|---|---|---|",
        ]
        lines += [
            f"| {r['task']} | {r['a']} | {r['b']} | {r['metric']} | {r['median_a']:.3g} | "
            f"{r['median_b']:.3g} | {r['U']:.1f} | {r['p_value']:.3g} | "
            f"{r['effect_size']:+.2f} |"
            for r in tests
        ]
        atomic_write_text(
            run_dir / "rank_tests.md",
            "# Mann-Whitney U per task (two-sided; per-run P and B)\n\n" + "\n".join(lines) + "\n",
        )
        summary["table2"] = {
            a: {
                t: {
                    k: getattr(summarise_task(runs), k)
                    for k in ("P", "M", "B", "P_min", "P_max", "runs_solving")
                }
                | {"P_evaluated": evaluated.get(a, {}).get(t)}
                for t, runs in per_task.items()
            }
            for a, per_task in times.items()
        }
        summary["rank_tests"] = tests
        made_files += REPORT_FILES
    summary["ancestor_light_shares"] = ancestor_light_shares(arena, pipeline)
    sets = ancestor_set_sizes(pipeline)
    if sets:
        summary["ancestor_sets"] = sets
    choices = auto_choices(pipeline)
    if choices:
        summary["auto_ancestors"] = choices
    # sha256 of every ancestor set's genomes and every finished group's X and F (`verify`)
    summary["fingerprints"] = run_fingerprints(run_dir)
    figures = run_dir / "figures"
    figures.mkdir(exist_ok=True)
    made = [
        figure_best_paths(arena, pipeline, figures / "best_paths.png"),
        figure_convergence(pipeline, figures / "convergence.png"),
        figure_source_fronts(pipeline, figures / "source_fronts.png"),
    ]
    summary["figures"] = [str(p.relative_to(run_dir)) for p in made if p is not None]
    atomic_write_text(run_dir / "summary.json", json.dumps(summary, indent=1, default=float))
    made_files += ["summary.json", *summary["figures"]]
    return summary


def main(argv: list[str] | None = None) -> int:
    """Entry point of `ros2 run fb_evolution report`."""
    parser = OneLineParser(
        prog="report",
        description="Rebuild Table 2, the rank tests and the figures of a run "
        "directory written by evolve (finished or not).",
    )
    parser.add_argument("run_dir", type=Path, help="the run directory")
    args = parser.parse_args(argv)
    if not (args.run_dir / "config.yaml").exists():
        return report_error(
            "report", f"{args.run_dir} has no config.yaml: not a run directory", USAGE_ERROR
        )
    written: list[str] = []
    try:
        with own(args.run_dir, ["report", *(sys.argv[1:] if argv is None else argv)]):
            write_report(args.run_dir, written)
    except (RunFileError, DirectoryInUse) as error:  # a damaged run file; evolve working there
        return report_error("report", error, USAGE_ERROR)
    except (ConfigError, OSError) as error:  # a broken config.yaml, an unreadable file
        return report_error("report", error, RUNTIME_ERROR)
    print(f"report: wrote {', '.join(written)} in {args.run_dir}")
    missing = [f for f in expected_files(args.run_dir) if f not in written]
    if missing:
        print(
            f"report: not yet made: {', '.join(missing)} (the groups they need have not "
            f"finished: the run is still going or was cut short; "
            f"{user_command('evolve', '--resume', str(args.run_dir))} continues it)"
        )
    return 0


def expected_files(run_dir: Path) -> list[str]:
    """What write_report makes of a finished run: REPORT_FILES, summary.json and the figures
    (the source stage's only if the run has one)."""
    config = load_run_config(Path(run_dir) / "config.yaml")
    figures = ["figures/best_paths.png", "figures/convergence.png"]
    if config.needs_source_stage:
        figures.append("figures/source_fronts.png")
    return [*REPORT_FILES, "summary.json", *figures]


if __name__ == "__main__":
    sys.exit(main())
