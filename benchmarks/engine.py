"""Benchmark: the engine's batched evaluation (fb_sim.engine.evaluate_genomes, compiled: the
rules of fb_sim.rules scheduled by fb_sim.fast) against the stepping episode (engine.BatchEpisode
of the whole batch, stepped from Python with fb_controller's network: the same rules, one call
per step) on the same batches (issue 6, issue 17).

Both run the same batches of the shipped arena: a target task (T1) and the source task (13
lights), N genomes x max_steps (860 x 200 by default), random genomes from a fixed seed; then a
batch of "evolved-like" genomes, random genomes kept only if they survive the whole episode
(random genomes mostly crash or stop early, which flatters the speed). Compilation (warm_up) is
not timed; each figure is the best of a few repeats, wall-clock.

Other processes on the machine slow the wall-clock figures: the load average is printed; run
with --threads 1 for the speed of one core.

Rover-steps are counted two ways, both printed:
- nominal: N x max_steps, whatever happens (the headline: comparable between batches and runs);
- lived: the sum of the episodes' lengths (steps until crash, finish or the end), the steps a
  simulator has to do at least; the fast engine skips even some of those (a rover at rest
  repeats its step: the step is not simulated again), reported as "computed".
Then the finish cut (fb_sim.finish_cut, what the target stage's batches are evaluated with):
per target task T1-T6, a batch of random genomes and one of survivors, the fast engine with
cut="finish" against it without: the share of the computed rover-steps the cut skipped (and the
"next-light" cut's share), and the ratio of the wall times; the target times are checked to be
identical. Its tables are built before the timing (once per task and process, ~0.35 s each).
The headline for the target-task batch of random genomes is the line before the cut's:
`engine: <nominal rover-steps/s> rover-steps/s (<ratio>x stepping)`; the last line is
`cut: skipped <share> of the computed target rover-steps, wall time with/without <ratio>`.

    ./run python benchmarks/engine.py                 # 860 x 200, 3 repeats
    ./run python benchmarks/engine.py --threads 1     # one core
    ./run python benchmarks/engine.py --no-cut        # without the cut's section
"""

from __future__ import annotations

import argparse
import os
import time

import numba
import numpy as np

from fb_controller.genome import random_genomes
from fb_controller.network import BatchedNetwork
from fb_sim import engine, fast
from fb_sim.arena import load_arena
from fb_sim.engine import run_episodes, surviving_genomes


def best_time(run, repeats):
    best = float("inf")
    result = None
    for _ in range(repeats):
        start = time.perf_counter()
        result = run()
        best = min(best, time.perf_counter() - start)
    return best, result


def lived(result):
    return int((result.steps_survived + result.crashed).sum())


def survivors(arena, task, n, seed):
    """n random genomes that survive the whole episode of `task` (drawn from a fixed seed)."""
    rng = np.random.default_rng(seed)
    kept = []
    while sum(len(k) for k in kept) < n:
        kept.append(surviving_genomes(arena, task, random_genomes(20 * n, rng)))
    return np.concatenate(kept)[:n]


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--genomes", type=int, default=860)
    parser.add_argument("--repeats", type=int, default=3, help="best of this many (fast: x3)")
    parser.add_argument("--threads", type=int, default=0, help="numba threads (0: all)")
    parser.add_argument("--seed", type=int, default=2024)
    parser.add_argument("--no-cut", action="store_true", help="skip the finish cut's section")
    args = parser.parse_args()
    if args.threads:
        numba.set_num_threads(args.threads)

    start = time.perf_counter()
    fast.warm_up()
    warm = time.perf_counter() - start
    arena = load_arena()
    n = args.genomes
    steps = arena.max_steps
    print(
        f"machine: {os.cpu_count()} CPUs, numba {numba.__version__} with "
        f"{numba.get_num_threads()} threads ({numba.threading_layer()} layer), load average "
        f"{' '.join(f'{v:.2f}' for v in os.getloadavg())}; warm_up {warm:.2f} s (not timed)"
    )
    print(f"arena {arena.name}, {n} genomes x {steps} steps = {n * steps} nominal rover-steps\n")

    batches = [
        ("random", "T1", random_genomes(n, np.random.default_rng(args.seed))),
        ("random", "source", random_genomes(n, np.random.default_rng(args.seed))),
        ("survivors", "T1", survivors(arena, "T1", n, args.seed + 1)),
        ("survivors", "source", survivors(arena, "source", n, args.seed + 2)),
    ]
    headline = None
    for kind, task, genomes in batches:
        nominal = len(genomes) * steps
        t_fast, (res_fast, computed) = best_time(
            lambda g=genomes, t=task: engine._evaluate(arena, t, g, False, None, False),
            3 * args.repeats,
        )
        t_step, res_step = best_time(
            lambda g=genomes, t=task: run_episodes(arena, t, BatchedNetwork(g), len(g)),
            args.repeats,
        )
        same = all(
            np.array_equal(getattr(res_fast, k), getattr(res_step, k))
            for k in ("f1", "f2", "target_time", "lights_reached", "steps_survived", "crashed")
        )
        lived_steps = lived(res_step)
        ratio = t_step / t_fast
        print(
            f"{kind:9s} {task:6s} {len(genomes)} genomes: lived {lived_steps} steps "
            f"({lived_steps / nominal:.0%} of nominal), crashed {res_step.crashed.mean():.0%}, "
            f"results identical: {same}"
        )
        print(
            f"  fast : {t_fast * 1e3:8.2f} ms  nominal {nominal / t_fast / 1e6:7.2f} M/s  "
            f"lived {lived_steps / t_fast / 1e6:7.2f} M/s  (computed {int(computed.sum())} "
            f"steps: {computed.sum() / t_fast / 1e6:.2f} M/s)"
        )
        print(
            f"  step : {t_step * 1e3:8.2f} ms  nominal {nominal / t_step / 1e6:7.2f} M/s  "
            f"lived {lived_steps / t_step / 1e6:7.2f} M/s"
        )
        print(f"  ratio: {ratio:.1f}x\n")
        if headline is None:
            headline = (nominal / t_fast, ratio)
    print("headline: target task T1, random genomes, nominal rover-steps (genomes x max_steps)")
    print(f"engine: {headline[0]:.0f} rover-steps/s ({headline[1]:.1f}x stepping)")
    if not args.no_cut:
        finish_cut_section(arena, n, args)


def finish_cut_section(arena, n, args):
    """Per target task, random genomes and survivors: the fast engine with the finish cut
    against it without (the same target times), skipped steps and the wall-time ratio."""
    print("\nthe finish cut (fb_sim.finish_cut): computed rover-steps skipped, wall time cut/full")
    totals = {"full": 0, "cut": 0, "t_full": 0.0, "t_cut": 0.0}
    for task in [name for name, t in arena.tasks.items() if not t.is_source]:
        batches = [
            ("random", random_genomes(n, np.random.default_rng([args.seed, 3]))),
            ("survivors", survivors(arena, task, n, args.seed + 3)),
        ]
        for kind, genomes in batches:
            runs = {}
            for cut in (None, "finish", "next-light"):
                engine._evaluate(arena, task, genomes, False, None, False, cut)  # tables built
                runs[cut] = best_time(
                    lambda g=genomes, c=cut, t=task: engine._evaluate(
                        arena, t, g, False, None, False, c
                    ),
                    3 * args.repeats,
                )
            (t_full, (full, computed)), (t_cut, (short, computed_cut)) = runs[None], runs["finish"]
            same = np.array_equal(full.target_time, short.target_time) and np.array_equal(
                full.target_time, runs["next-light"][1][0].target_time
            )
            skipped = 1.0 - computed_cut.sum() / computed.sum()
            next_skipped = 1.0 - runs["next-light"][1][1].sum() / computed.sum()
            print(
                f"cut {task:3s} {kind:9s}: skipped {skipped:5.1%} of {int(computed.sum())} "
                f"computed steps (next-light {next_skipped:5.1%}), {t_cut * 1e3:7.2f} / "
                f"{t_full * 1e3:7.2f} ms = {t_cut / t_full:.2f}, target times identical: {same}"
            )
            totals["full"] += int(computed.sum())
            totals["cut"] += int(computed_cut.sum())
            totals["t_full"] += t_full
            totals["t_cut"] += t_cut
    print(
        f"cut: skipped {1.0 - totals['cut'] / totals['full']:.1%} of the computed target "
        f"rover-steps, wall time with/without {totals['t_cut'] / totals['t_full']:.2f}"
    )


if __name__ == "__main__":
    main()
