"""The automatic choice's rules (fb_evolution.choice): what they cost is what they spend, the
portfolio's shares, racing's schedule, determinism, and the charge a run pays for its rule."""

import json

import numpy as np
import pytest

from fb_controller.genome import GENE_LOWER, GENE_UPPER, GENOME_LENGTH
from fb_evolution.choice import (
    RACE_GENERATIONS,
    RULES,
    charged_generations,
    choose_by_rule,
    portfolio_counts,
    race_rounds,
    rule_evaluations,
)
from fb_evolution.library import AncestorSet
from fb_evolution.nsga2 import NSGA2Config
from fb_evolution.pipeline import LocalEvaluator
from fb_sim.arena import load_arena


class Counting:
    """LocalEvaluator that counts the genomes it is given."""

    def __init__(self) -> None:
        self.inner = LocalEvaluator(load_arena())
        self.genomes = 0

    def evaluate(self, task, genomes):
        self.genomes += len(genomes)
        return self.inner.evaluate(task, genomes)


def library_sets(sizes, seed=0):
    rng = np.random.default_rng(seed)
    return [
        AncestorSet(
            name=f"lab/source/{k}",
            ancestry="EMO" if k % 2 else "ESO",
            objectives=("f2_light_reaching",),
            X=rng.uniform(GENE_LOWER, GENE_UPPER, (n, GENOME_LENGTH)),
            F=np.zeros((n, 1)),
            source_task="source",
            source_lights=np.zeros((1, 2)),
            arena_name="lab",
            arena_sha256="a" * 64,
            maze_sha256="m" * 64,
            stage="source",
            seed=k,
            commit="c",
            run_dir="r",
            config={},
        )
        for k, n in enumerate(sizes)
    ]


def config(pop):
    return NSGA2Config(pop_size=pop, xl=tuple(GENE_LOWER), xu=tuple(GENE_UPPER), n_obj=1)


def test_race_rounds_halve_until_one_set_is_left():
    assert race_rounds(1) == []
    assert race_rounds(2) == [(2, RACE_GENERATIONS)]
    assert race_rounds(5) == [(5, RACE_GENERATIONS), (2, 2 * RACE_GENERATIONS)]
    assert race_rounds(9) == [(9, 8), (4, 16), (2, 32)]


@pytest.mark.parametrize(
    "best, sizes, slots, expected",
    [
        ([3, 1, 0], [10, 10, 10], 8, [6, 2, 0]),  # in proportion to the best-level genomes
        ([0, 0, 0], [10, 10, 10], 7, [3, 2, 2]),  # none past light 0: equal shares, earlier first
        ([5, 5], [2, 10], 8, [2, 6]),  # a small set's excess goes to the other
        ([1, 0], [3, 3], 6, [3, 3]),  # only zero-weight sets left: they fill it
        ([4, 4], [2, 2], 10, [2, 2]),  # never more than the sets hold
    ],
)
def test_portfolio_counts(best, sizes, slots, expected):
    counts = portfolio_counts(best, sizes, slots)
    assert counts == expected
    assert sum(counts) == min(slots, sum(sizes))
    assert all(c <= s for c, s in zip(counts, sizes, strict=True))


@pytest.mark.parametrize("rule", RULES)
def test_a_rule_spends_what_it_is_charged_and_chooses_deterministically(rule):
    sets = library_sets([6, 5, 6, 4, 3])
    pop = 6
    counting = Counting()
    choice = choose_by_rule(rule, sets, "T1", counting, config(pop), seed=11)
    assert (
        counting.genomes
        == choice.evaluations
        == rule_evaluations(rule, [len(s) for s in sets], pop)
    )
    assert charged_generations(rule, [len(s) for s in sets], pop) == -(-choice.evaluations // pop)
    assert 0 < len(choice.seeds) <= pop
    again = choose_by_rule(rule, sets, "T1", Counting(), config(pop), seed=11)
    assert again.chosen == choice.chosen and np.array_equal(again.seeds, choice.seeds)
    genomes = np.vstack([s.X for s in sets])
    # every seed is a library genome
    assert all((np.abs(genomes - x).sum(axis=1) == 0).any() for x in choice.seeds)
    if rule != "portfolio":
        assert choice.chosen in [s.name for s in sets]
        chosen = next(s for s in sets if s.name == choice.chosen)
        assert np.array_equal(choice.seeds, chosen.X)
    else:
        assert len(choice.seeds) == pop and sum(choice.record["counts"]) == pop


def test_racing_keeps_half_by_score_and_its_winner_survived_every_round():
    sets = library_sets([6, 6, 6, 6, 6], seed=3)
    choice = choose_by_rule("racing", sets, "T4", Counting(), config(6), seed=2)
    rounds = choice.record["rounds"]
    assert [len(r["sets"]) for r in rounds] == [5, 2]
    assert [len(r["kept"]) for r in rounds] == [2, 1]
    assert rounds[1]["sets"] == sorted(rounds[0]["kept"], key=[s.name for s in sets].index)
    assert rounds[1]["kept"] == [choice.chosen]
    for r in rounds:  # the kept ones are those with the largest scores
        scores = r["scores"]
        kept_worst = min(tuple(scores[k]) for k in r["kept"])
        assert all(tuple(scores[n]) <= kept_worst for n in r["sets"] if n not in r["kept"])


def test_an_unknown_rule_is_refused():
    with pytest.raises(ValueError, match="unknown rule"):
        rule_evaluations("oracle", [3], 3)


# --- the pipeline: an `auto` run pays for its rule -----------------------------------------


def test_an_auto_run_is_charged_its_rules_evaluations(tmp_path):
    from fb_evolution.experiment import load_experiment
    from fb_evolution.library import AncestorLibrary
    from fb_evolution.pipeline import Pipeline, write_config

    arena = load_arena()
    db = tmp_path / "lib.sqlite"
    sets = library_sets([8, 8, 5])
    from fb_evolution.library import maze_sha256

    with AncestorLibrary(db) as library:
        for s in sets:
            library.add(
                AncestorSet(
                    **{**s.__dict__, "maze_sha256": maze_sha256(arena), "arena_name": arena.name}
                )
            )
    common = [
        "target.ancestries=[auto]",
        f"ancestors.library={db}",
        "target.tasks=[T1]",
        "target.population=8",
        "target.runs=2",
        "target.generations=40",
    ]
    for rule in RULES:
        config = load_experiment(
            "smoke",
            assignments=[*common, f"ancestors.rule={rule}", "ancestors.charge=true"],
            seed=5,
        )
        run_dir = tmp_path / rule
        write_config(config, run_dir, {})
        counting = Counting()
        pipeline = Pipeline(config, run_dir, counting)
        (group,) = pipeline.groups
        charge = charged_generations(rule, [8, 8, 5], 8)
        assert group.generations == 40 - charge
        pipeline.run()
        choice = json.loads((run_dir / "ancestors" / "auto-T1.json").read_text())
        assert choice["rule"] == rule and choice["charged_generations"] == charge
        # the runs evolve the charged generations fewer: the rule's evaluations (once per
        # task, shared by its runs) plus the runs' come to at most a fixed choice's budget
        # per run, rounded up to a whole generation
        spent_by_runs = counting.genomes - choice["evaluations"]
        assert spent_by_runs == 2 * 8 * (40 - charge)
        assert choice["evaluations"] + 8 * (40 - charge) <= 8 * 40 + 8 - 1
    uncharged = load_experiment("smoke", assignments=[*common, "ancestors.rule=racing"], seed=5)
    (group,) = Pipeline(uncharged, tmp_path / "free", Counting()).groups
    assert group.generations == 40  # smoke's charge: false


def test_target_ancestries_wait_only_for_their_own_source_groups(tmp_path):
    from fb_evolution.experiment import load_experiment
    from fb_evolution.pipeline import Pipeline

    cma = load_experiment("smoke", assignments=["source.algorithms=[nsga2, mo-cma-es]"])
    pipeline = Pipeline(cma, tmp_path, Counting())
    assert pipeline.ancestries_ready(set()) == set()
    assert pipeline.ancestries_ready({"source-EMO"}) == set()
    assert pipeline.ancestries_ready({"source-EMO-CMA"}) == set()
    assert pipeline.ancestries_ready({"source-EMO", "source-ESO"}) == {"EMO", "ESO", "random"}
    assert pipeline.ancestries_ready({"source-EMO", "source-ESO", "source-EMO-CMA"}) == {
        "EMO",
        "ESO",
        "random",
        "EMO-CMA",
        "auto",
    }
    plain = Pipeline(load_experiment("smoke"), tmp_path, Counting())
    assert plain.ancestries_ready({"source-EMO", "source-ESO"}) == {"EMO", "ESO", "random", "auto"}
