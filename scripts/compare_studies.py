"""Two studies of the same family side by side: the paired tests they share, and which
conclusions hold in both (e.g. the tie rule `random` against `parents`).

For every pair of starts and metric both studies test, a conclusion is the direction of the
difference (which start has the larger mean; for best time, the smaller) when its p-value is
below ALPHA. It *holds* when both studies draw it; it *is lost* when one study draws it and the
other draws none; it *flips* when they draw opposite ones; neither draws one: *none*.

Usage: ./run python scripts/compare_studies.py STUDY_A STUDY_B OUT.md [--names A B]
(STUDY_* a study directory, or a published one: any directory with summary.json)
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

ALPHA = 0.05


def conclusion(row: dict) -> str | None:
    """ "a" or "b" (the better start), or None when the test does not reach ALPHA."""
    if row["p_value"] >= ALPHA or row["mean_a"] == row["mean_b"]:
        return None
    larger_a = row["mean_a"] > row["mean_b"]
    better_a = not larger_a if row["metric"] == "best_time" else larger_a
    return "a" if better_a else "b"


def verdict(x: str | None, y: str | None) -> str:
    if x is None and y is None:
        return "none"
    if x == y:
        return "holds"
    if x is None or y is None:
        return "is lost"
    return "flips"


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("a", type=Path)
    parser.add_argument("b", type=Path)
    parser.add_argument("out", type=Path)
    parser.add_argument("--names", nargs=2, default=None, metavar=("A", "B"))
    args = parser.parse_args()
    sa, sb = (json.loads((d / "summary.json").read_text()) for d in (args.a, args.b))
    na, nb = args.names or (args.a.name, args.b.name)
    if sa["family"]["sha256"] != sb["family"]["sha256"]:
        trails_a, trails_b = set(sa["per_trail"]), set(sb["per_trail"])
        if trails_a != trails_b:
            raise SystemExit("error: the studies are not on the same trails")
    tests_b = {(r["a"], r["b"], r["metric"]): r for r in sb["paired_tests"]}
    lines = [
        f"# {na} and {nb} side by side",
        "",
        f"Studies: `{na}` ({args.a}/summary.json) and `{nb}` ({args.b}/summary.json), "
        f"{sa['trails']} and {sb['trails']} trails of family `{sa['family']['name']}`. "
        f"Paired Wilcoxon signed-rank across trails; a conclusion is the better start "
        f"when p < {ALPHA} (`scripts/compare_studies.py`).",
        "",
        "## Starts",
        "",
        f"| start | mean success rate ({na}) | ({nb}) | mean P % ({na}) | ({nb}) "
        f"| trails solved in some run ({na}) | ({nb}) |",
        "|---|---:|---:|---:|---:|---:|---:|",
    ]
    for start in [s for s in sa["starts"] if s in sb["starts"]]:
        x, y = sa["starts"][start], sb["starts"][start]
        lines.append(
            f"| {start} | {x['success_rate']:.3f} | {y['success_rate']:.3f} | "
            f"{x['mean_P']:.1f} | {y['mean_P']:.1f} | "
            f"{x['trails_solved_in_some_run']} | {y['trails_solved_in_some_run']} |"
        )
    lines += [
        "",
        "## Paired tests",
        "",
        f"| a | b | metric | wins a–b ({na}) | p ({na}) | wins a–b ({nb}) | p ({nb}) "
        f"| better ({na}) | better ({nb}) | conclusion |",
        "|---|---|---|---:|---:|---:|---:|---|---|---|",
    ]
    counts: dict[str, int] = {}
    for row in sa["paired_tests"]:
        other = tests_b.get((row["a"], row["b"], row["metric"]))
        if other is None:
            continue
        ca, cb = conclusion(row), conclusion(other)
        v = verdict(ca, cb)
        counts[v] = counts.get(v, 0) + 1
        name = {"a": row["a"], "b": row["b"], None: "–"}
        lines.append(
            f"| {row['a']} | {row['b']} | {row['metric']} | "
            f"{row['a_better']}–{row['b_better']} | {row['p_value']:.3g} | "
            f"{other['a_better']}–{other['b_better']} | {other['p_value']:.3g} | "
            f"{name[ca]} | {name[cb]} | {v} |"
        )
    lines += [
        "",
        "Conclusions: " + ", ".join(f"{k} {v}" for k, v in sorted(counts.items())) + ".",
        "",
    ]
    args.out.write_text("\n".join(lines))
    print(f"wrote {args.out}: " + ", ".join(f"{k} {v}" for k, v in sorted(counts.items())))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
