"""Our NSGA-II against pymoo's NSGA2 on ZDT1-3 (issue 5), reduced form; the full form (pop 100 x
250 generations) is ``benchmarks/zdt_pymoo.py``.

Population 100: at 40, our NSGA-II (under either tie rule) loses ZDT2's front in about a third
to a half of the seeds (20 seeds: 6 collapsed under "parents", 12 under "random") where pymoo's
loses none, so a median of 5 there measures that luck, not the algorithm (README: benchmarks).

Same population, generations and operators for both (SBX eta 15 at rate 1 per pair, polynomial
mutation eta 20 at rate 1/n_var per gene), pymoo's own ZDT problems, 5 seeds. Pass: the median
hypervolume of our final non-dominated set (reference (1.1, 1.1); only points dominating it
count) is at least 98% of pymoo's median.
"""

import statistics

import numpy as np
import pytest

from fb_evolution.nsga2 import NSGA2Config, minimize, non_dominated
from fb_evolution.stats import hypervolume_2d

pymoo = pytest.importorskip("pymoo")
from pymoo.algorithms.moo.nsga2 import NSGA2  # noqa: E402
from pymoo.indicators.hv import HV  # noqa: E402
from pymoo.operators.crossover.sbx import SBX  # noqa: E402
from pymoo.operators.mutation.pm import PM  # noqa: E402
from pymoo.optimize import minimize as pymoo_minimize  # noqa: E402
from pymoo.problems import get_problem  # noqa: E402

REF = np.array([1.1, 1.1])
POP, GENERATIONS, N_VAR, SEEDS = 100, 100, 30, (1, 2, 3, 4, 5)


def ours(problem, seed, ties):
    config = NSGA2Config(POP, problem.xl, problem.xu, 2, eta_c=15.0, eta_m=20.0, ties=ties)
    return non_dominated(minimize(lambda X: problem.evaluate(X), config, GENERATIONS, seed))[1]


def theirs(problem, seed):
    algorithm = NSGA2(
        pop_size=POP,
        crossover=SBX(eta=15.0, prob=1.0),
        mutation=PM(eta=20.0, prob=1.0, prob_var=1.0 / problem.n_var),
    )
    result = pymoo_minimize(problem, algorithm, ("n_gen", GENERATIONS), seed=seed, verbose=False)
    assert result.algorithm.evaluator.n_eval == POP * GENERATIONS  # same budget as ours
    return result.F


@pytest.fixture(scope="module")
def pymoo_medians():
    """pymoo's median hypervolume per problem (computed once for both tie rules)."""
    return {
        name: statistics.median(
            hypervolume_2d(theirs(get_problem(name, n_var=N_VAR), s), REF) for s in SEEDS
        )
        for name in ("zdt1", "zdt2", "zdt3")
    }


@pytest.mark.parametrize("ties", ["random", "parents"])
@pytest.mark.parametrize("name", ["zdt1", "zdt2", "zdt3"])
def test_hypervolume_within_two_percent_of_pymoo(name, ties, pymoo_medians):
    problem = get_problem(name, n_var=N_VAR)
    hv_ours = [hypervolume_2d(ours(problem, s, ties), REF) for s in SEEDS]
    m_ours, m_theirs = statistics.median(hv_ours), pymoo_medians[name]
    print(
        f"{name} ({ties} ties): median HV ours {m_ours:.4f}, pymoo {m_theirs:.4f}, "
        f"ratio {m_ours / m_theirs:.4f}"
    )
    assert m_theirs > 0
    assert m_ours >= 0.98 * m_theirs


def test_our_hypervolume_equals_pymoos():
    rng = np.random.default_rng(0)
    indicator = HV(ref_point=REF)
    for _ in range(20):
        F = rng.random((rng.integers(1, 60), 2)) * 1.3 - 0.1  # some beyond the reference
        assert hypervolume_2d(F, REF) == pytest.approx(indicator(F), abs=1e-12)
    F = get_problem("zdt3").pareto_front()
    assert hypervolume_2d(F, REF) == pytest.approx(indicator(F), rel=1e-12)
