"""Our NSGA-II against pymoo's NSGA2 on ZDT1-3 (issue 5), reduced form; the full form (pop 100 x
250 generations) is ``benchmarks/zdt_pymoo.py``.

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
POP, GENERATIONS, N_VAR, SEEDS = 40, 100, 30, (1, 2, 3, 4, 5)


def ours(problem, seed):
    config = NSGA2Config(POP, problem.xl, problem.xu, 2, eta_c=15.0, eta_m=20.0)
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


@pytest.mark.parametrize("name", ["zdt1", "zdt2", "zdt3"])
def test_hypervolume_within_two_percent_of_pymoo(name):
    problem = get_problem(name, n_var=N_VAR)
    hv_ours = [hypervolume_2d(ours(problem, s), REF) for s in SEEDS]
    hv_theirs = [hypervolume_2d(theirs(problem, s), REF) for s in SEEDS]
    m_ours, m_theirs = statistics.median(hv_ours), statistics.median(hv_theirs)
    print(f"{name}: median HV ours {m_ours:.4f}, pymoo {m_theirs:.4f}, "
          f"ratio {m_ours / m_theirs:.4f}")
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
