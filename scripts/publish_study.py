"""Copy a finished study's small results into a docs directory and write its README.md.

The README is the study's own summary.md (every number in it comes from the study's files) with
the provenance, the family's trails and wall times, around the hand-written discussion in
DOCS_DIR/discussion.md (if there is one).

Usage: ./run python scripts/publish_study.py STUDY_DIR DOCS_DIR [--reproduce "COMMAND"]
  e.g. scripts/publish_study.py runs/study-n30 docs/results/families/first-study
"""

from __future__ import annotations

import argparse
import json
import re
import shutil
import subprocess
import sys
from pathlib import Path

SMALL_FILES = (
    "study.yaml",
    "provenance.json",
    "family.yaml",
    "summary.md",
    "summary.json",
    "relatedness.csv",
)
OPTIONAL_FILES = ("timing.json",)


def session_times(study: Path) -> str | None:
    """The study's timing.json as a table: one row per session, its parts in minutes."""
    path = study / "timing.json"
    if not path.exists():
        return None
    sessions = json.loads(path.read_text())
    parts = list(dict.fromkeys(k for s in sessions for k in s["seconds"]))
    lines = [
        "| session | evaluation | outcome | " + " | ".join(parts) + " | total |",
        "|---|---|---|" + "---:|" * (len(parts) + 1),
    ]
    for s in sessions:
        cells = [f"{s['seconds'][k] / 60:.1f} min" if k in s["seconds"] else "–" for k in parts]
        lines.append(
            f"| {s['started'][:19]} | {s['evaluation']} | {s['outcome']} | "
            + " | ".join(cells)
            + f" | {s['total_seconds'] / 60:.1f} min |"
        )
    return "\n".join(lines)


def wall_times(study: Path) -> str:
    """Seconds spent per experiment and stage, from the groups' results files (the groups of
    an experiment one after another, as the simulator-node path runs them)."""
    lines = [
        "| experiment | source stage | target stage (all trails) | groups |",
        "|---|---:|---:|---:|",
    ]
    for run in sorted(p for p in study.glob("experiment*") if p.is_dir()):
        source = target = 0.0
        groups = 0
        for path in (run / "results").glob("*.json"):
            r = json.loads(path.read_text())
            groups += 1
            if r["stage"] == "source":
                source += r["seconds"]
            else:
                target += r["seconds"]
        lines.append(f"| {run.name} | {source / 60:.1f} min | {target / 60:.1f} min | {groups} |")
    return "\n".join(lines)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("study", type=Path)
    parser.add_argument("docs", type=Path)
    parser.add_argument(
        "--reproduce",
        default="scripts/reproduce_study.sh",
        help="the command that reproduces the study (named in the README)",
    )
    args = parser.parse_args()
    study, docs = args.study.resolve(), args.docs
    docs.mkdir(parents=True, exist_ok=True)
    (docs / "trails").mkdir(exist_ok=True)
    (docs / "figures").mkdir(exist_ok=True)
    names = [*SMALL_FILES, *(n for n in OPTIONAL_FILES if (study / n).exists())]
    copies = [docs / name for name in names]
    for name in names:
        shutil.copy2(study / name, docs / name)
    for table in sorted((study / "trails").glob("*.md")):
        shutil.copy2(table, docs / "trails" / table.name)
        copies.append(docs / "trails" / table.name)
    for png in (study / "figures").glob("*.png"):
        shutil.copy2(png, docs / "figures" / png.name)
    # The published files speak of the repository, not of the machine they were made on.
    where = f"runs/{study.name}"
    for path in copies:
        text = path.read_text().replace(str(study), where)
        # the same study directory where it ran (maybe another checkout)
        text = re.sub(rf"/[^\s\"']*/runs/{re.escape(study.name)}\b", where, text)
        if study.parent.name == "runs":  # the repository the study ran in
            text = text.replace(str(study.parent.parent), ".")
        path.write_text(text)
    summary = json.loads((docs / "summary.json").read_text())
    provenance = summary["provenance"]
    body = (docs / "summary.md").read_text().split("\n", 2)[2]  # without its title line
    discussion = (
        (docs / "discussion.md").read_text()
        if (docs / "discussion.md").exists()
        else "(discussion to be written)\n"
    )
    analysed = (
        subprocess.run(
            ["git", "rev-parse", "HEAD"], capture_output=True, text=True, cwd=Path(__file__).parent
        ).stdout.strip()
        or "unknown"
    )
    import yaml

    base = yaml.safe_load((docs / "family.yaml").read_text())["generator"]["base_arena"]["name"]
    timing = session_times(study)
    times = (
        f"Wall time on this 2-core machine, per `study` session and part "
        f"([timing.json](timing.json)):\n\n{timing}"
        if timing
        else f"Wall time on this 2-core machine (evolution only, from the groups' results "
        f"files):\n\n{wall_times(study)}"
    )
    readme = f"""# Family Bootstrapping across {summary["trails"]} generated trails

Reproduce: `{args.reproduce}` (it runs `{" ".join(provenance.get("command", []))}`
and this script). Evolved at commit `{provenance.get("commit", "unknown")}`, evolution seed
{summary["seed"]}, generator seed {summary["family"]["generator_seed"]}; started
{provenance.get("started", "?")}. Analysis (`study --analyse`) at commit `{analysed}`.
The family is [family.yaml](family.yaml) (an arena file: walls and start of `{base}`, the
source tasks `{"`, `".join(summary["family"]["source_tasks"])}`, the trails with their acceptance
verdicts); the study's config is [study.yaml](study.yaml).

{discussion}
{body}
## Files

- per-trail tables: [trails/](trails/); every measure and outcome per trail and start:
  [relatedness.csv](relatedness.csv); everything as data: [summary.json](summary.json)
- ![outcomes](figures/outcomes.png)
- ![relatedness](figures/relatedness.png)

{times}

Trails: {", ".join(t.stem for t in sorted((docs / "trails").glob("*.md")))}.
"""
    (docs / "README.md").write_text(readme)
    print(f"published {study} to {docs}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
