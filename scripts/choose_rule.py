"""Step 3 of the second study's protocol (docs/results/families/frozen/README.md): choose the
automatic choice's rule on the tuning study's trails, then report how every rule did on the
held-out study, the chosen one as the test.

The choice: the highest mean success rate across the tuning trails; ties broken by the higher
mean P, then by fewer evaluations, then in the order probe, portfolio, racing. The test (issue
15): on the held-out trails, the chosen rule's success rate against the best fixed choice's
(paired Wilcoxon, wins), and how often its pick was the best fixed start.

Usage: ./run python scripts/choose_rule.py TUNING_STUDY HELD_OUT_STUDY OUT.md
(each a study directory or a published one: a directory with summary.json)
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

ORDER = ("probe", "portfolio", "racing")


def evaluations(rule: dict) -> float:
    values = [e["evaluations"] for e in rule["per_trail"].values() if e["evaluations"]]
    return sum(values) / len(values) if values else 0.0


def main() -> int:
    tuning, held_out, out = (Path(p) for p in sys.argv[1:4])
    a = json.loads((tuning / "summary.json").read_text())
    h = json.loads((held_out / "summary.json").read_text())
    rules = [r for r in a["auto_rules"] if r["summary"]]
    ranked = sorted(
        rules,
        key=lambda r: (
            -r["summary"]["success_rate"],
            -r["summary"]["mean_P"],
            evaluations(r),
            ORDER.index(r["rule"]),
        ),
    )
    chosen = ranked[0]["rule"]
    lines = [
        "# The automatic choice's rule: chosen on one family, tested on another",
        "",
        f"Tuning: {tuning}/summary.json ({a['trails']} trails, family "
        f"`{a['family']['name']}`); held out: {held_out}/summary.json ({h['trails']} "
        f"trails, family `{h['family']['name']}`). `scripts/choose_rule.py`.",
        "",
        "## The choice, on the tuning trails",
        "",
        "| rank | rule | mean success rate | mean P % | evaluations before the run "
        "| best fixed choice | its mean success rate |",
        "|---:|---|---:|---:|---:|---|---:|",
    ]
    fixed_a = a["starts"]
    for k, r in enumerate(ranked, 1):
        best = r["best_fixed"]
        lines.append(
            f"| {k} | {r['rule']} | {r['summary']['success_rate']:.3f} | "
            f"{r['summary']['mean_P']:.1f} | {evaluations(r):.0f} | {best} | "
            f"{fixed_a[best]['success_rate']:.3f} |"
        )
    lines += [
        "",
        f"Chosen: **{chosen}**.",
        "",
        "## On the held-out trails",
        "",
        "| rule | role | mean success rate | best fixed choice | its mean success rate "
        "| wins rule–fixed | p (success rate) | picked the best fixed start |",
        "|---|---|---:|---|---:|---:|---:|---:|",
    ]
    verdict = None
    for r in sorted(
        (r for r in h["auto_rules"] if r["summary"]),
        key=lambda r: (r["rule"] != chosen, ORDER.index(r["rule"])),
    ):
        test = next((t for t in r["tests_vs_best_fixed"] if t["metric"] == "success_rate"), None)
        best = r["best_fixed"]
        role = (
            "the test" + (" (and the baseline)" if chosen == "probe" else "")
            if r["rule"] == chosen
            else "baseline"
            if r["rule"] == "probe"
            else "further rule"
        )
        wins = f"{test['a_better']}–{test['b_better']}" if test else "–"
        p = f"{test['p_value']:.3g}" if test else "–"
        lines.append(
            f"| {r['rule']} | {role} | {r['summary']['success_rate']:.3f} | {best} | "
            f"{h['starts'][best]['success_rate']:.3f} | {wins} | {p} | "
            f"{r['picked_best']} of {r['decided']} |"
        )
        if r["rule"] == chosen and test:
            verdict = (bool(r["decided"] and r["picked_best"] >= r["decided"] / 2), test, r)
    if verdict:
        half, test, r = verdict
        lines += [
            "",
            "## The goal",
            "",
            f"- at least as good as the best fixed choice: "
            f"{'met' if test['mean_a'] >= test['mean_b'] else 'not met'} on the means "
            f"({test['mean_a']:.3f} against {test['mean_b']:.3f}; wins "
            f"{test['a_better']}–{test['b_better']}, p = {test['p_value']:.3g}: "
            f"{'no' if test['p_value'] >= 0.05 else 'a'} significant difference);",
            f"- picks the best fixed start on at least half of the trails where one is "
            f"best: {'met' if half else 'not met'} ({r['picked_best']} of {r['decided']}).",
            "",
        ]
    out.write_text("\n".join(lines) + "\n")
    print(f"chosen {chosen}; wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
