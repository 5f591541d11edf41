"""Benchmark: fb_evolution's NSGA-II against pymoo's NSGA2 on ZDT1, ZDT2, ZDT3 (issue 5).

Both algorithms get the same population, generations and operators (SBX eta 15, rate 1 per pair;
polynomial mutation eta 20, rate 1/n_var per gene) and the reference problems of pymoo
(``pymoo.problems.get_problem``). Reported: per problem the median over seeds of the final
non-dominated set's hypervolume (reference point (1.1, 1.1), both minimised; only points that
dominate the reference count, which matters for ZDT3), for both, and ours / pymoo's.
Pass criterion: ours >= 0.98 x pymoo's on every problem. Also counted: the seeds whose final
front has collapsed (its points span less than LOST in f1), per algorithm.

The mating tournament can be chosen on both sides (``--tournament``, ``--pymoo-tournament``):
ours compares ranks by default (the NSGA-II paper's crowded comparison), pymoo dominance (Deb's C
code). At small populations that difference, not survival, is what loses ZDT2's front.

    PYTHONPATH=src/fb_evolution python benchmarks/zdt_pymoo.py            # pop 100 x 250 gens
    PYTHONPATH=src/fb_evolution python benchmarks/zdt_pymoo.py --pop 40 --generations 100
    ... --pop 40 --generations 100 --seeds 20 --problems zdt2 --tournament dominance
    ... --pop 40 --generations 100 --seeds 20 --problems zdt2 --pymoo-tournament rank
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time

import numpy as np
from pymoo.algorithms.moo.nsga2 import NSGA2
from pymoo.indicators.hv import HV
from pymoo.operators.crossover.sbx import SBX
from pymoo.operators.mutation.pm import PM
from pymoo.optimize import minimize as pymoo_minimize
from pymoo.problems import get_problem

from fb_evolution.nsga2 import NSGA2Config, minimize, non_dominated
from fb_evolution.stats import hypervolume_2d

REF = np.array([1.1, 1.1])
PYMOO_TOURNAMENT = {"dominance": "comp_by_dom_and_crowding", "rank": "comp_by_rank_and_crowding"}
LOST = 1e-3
"""A run has lost the front when its final non-dominated points span less than this in f1."""
ETA_C = 15.0
ETA_M = 20.0


def ours(problem, pop, generations, seed, ties="random", tournament="rank"):
    config = NSGA2Config(
        pop, problem.xl, problem.xu, 2, eta_c=ETA_C, eta_m=ETA_M, ties=ties, tournament=tournament
    )
    state = minimize(lambda X: problem.evaluate(X), config, generations, seed)
    return non_dominated(state)[1]


def theirs(problem, pop, generations, seed, tournament="dominance"):
    algorithm = NSGA2(
        pop_size=pop,
        crossover=SBX(eta=ETA_C, prob=1.0),
        mutation=PM(eta=ETA_M, prob=1.0, prob_var=1.0 / problem.n_var),
    )
    # pymoo's own switch between its tournament rules (its default: comp_by_dom_and_crowding)
    algorithm.tournament_type = PYMOO_TOURNAMENT[tournament]
    result = pymoo_minimize(problem, algorithm, ("n_gen", generations), seed=seed, verbose=False)
    return result.F


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--pop", type=int, default=100)
    parser.add_argument("--generations", type=int, default=250)
    parser.add_argument("--n-var", type=int, default=30)
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--problems", nargs="+", default=["zdt1", "zdt2", "zdt3"])
    parser.add_argument(
        "--ties",
        choices=["random", "parents"],
        default="random",
        help="our survival's tie rule (default random, the paper preset's)",
    )
    parser.add_argument(
        "--tournament",
        choices=["rank", "dominance"],
        default="rank",
        help="our mating tournament's rule (default rank, the paper preset's)",
    )
    parser.add_argument(
        "--pymoo-tournament",
        choices=["rank", "dominance"],
        default="dominance",
        help="pymoo's tournament (default dominance, pymoo's own default)",
    )
    args = parser.parse_args(argv)

    print(
        f"pop {args.pop} x {args.generations} generations, n_var {args.n_var}, "
        f"{args.seeds} seeds, HV ref {tuple(REF.tolist())}, our ties {args.ties}, "
        f"our tournament {args.tournament}, pymoo's tournament {args.pymoo_tournament}"
    )
    print(
        f"{'problem':8} {'ours':>8} {'pymoo':>8} {'ratio':>7}  {'ours s':>7} {'pymoo s':>7}"
        f"  {'lost: ours':>10} {'pymoo':>5}"
    )
    passed = True
    for name in args.problems:
        problem = get_problem(name, n_var=args.n_var)
        hv_ours, hv_theirs, t_ours, t_theirs = [], [], 0.0, 0.0
        lost_ours = lost_theirs = 0
        for seed in range(1, args.seeds + 1):
            t0 = time.perf_counter()
            F = ours(problem, args.pop, args.generations, seed, args.ties, args.tournament)
            t1 = time.perf_counter()
            G = theirs(problem, args.pop, args.generations, seed, args.pymoo_tournament)
            t2 = time.perf_counter()
            t_ours += t1 - t0
            t_theirs += t2 - t1
            hv_ours.append(hypervolume_2d(F, REF))
            hv_theirs.append(hypervolume_2d(G, REF))
            lost_ours += int(np.ptp(F[:, 0]) < LOST)
            lost_theirs += int(np.ptp(G[:, 0]) < LOST)
            # Cross-check our exact sweep against pymoo's (moocore's) hypervolume.
            assert abs(hv_theirs[-1] - HV(ref_point=REF)(G)) < 1e-9
        m_ours = statistics.median(hv_ours)
        m_theirs = statistics.median(hv_theirs)
        ratio = m_ours / m_theirs
        passed &= ratio >= 0.98
        print(
            f"{name:8} {m_ours:8.4f} {m_theirs:8.4f} {ratio:7.4f}  {t_ours:7.2f} {t_theirs:7.2f}"
            f"  {lost_ours:10d} {lost_theirs:5d}"
        )
    print("PASS" if passed else "FAIL", "(ours >= 0.98 x pymoo, median of seeds)")
    return 0 if passed else 1


if __name__ == "__main__":
    sys.exit(main())
