"""Where the engine's time goes, stage by stage, for long-lived rovers (one thread).

The batched evaluation (fb_sim.fast) runs each step as stages: IR, light, the network, the move,
then the collision, lights and scores. This script records the poses of genomes that live the
whole episode, then times each stage's rule function alone over those poses, in compiled loops
of its own (one thread), beside the whole kernel on the same genomes (one thread). The kernel
interleaves LANES episodes so that their stages can overlap in the CPU, and it does work of its
own (the lanes, the sums, a rover at rest); the shares say which rule a faster engine would have
to make cheaper. Last, the kernel with 1, 2, 4 and 8 lanes. This machine's speed varies from
minute to minute: compare figures of one run.

- IR: fb_sim.rules.ir.sense_ir at every recorded pose;
- light: fb_sim.rules.light.sense_light at every pose, the task's first light lit (all on a
  source task);
- network: fb_sim.rules.network.network_outputs of each genome for the IR and light inputs
  sensed at its poses;
- move and the rest: arc_move from each pose, the collision test and reach_lights at the pose
  reached.

Usage: ./run python benchmarks/engine_stages.py [--task T1] [--genomes 430]
Figures printed, never asserted.
"""

from __future__ import annotations

import argparse
import math
import time

import numba
import numpy as np
from numba import njit

from fb_controller.genome import random_genomes
from fb_sim.arena import load_arena
from fb_sim.engine import surviving_genomes
from fb_sim.fast import LANES, _run_batch, run_batch, warm_up
from fb_sim.finish_cut import no_cut_table
from fb_sim.rules.collision import touches_wall
from fb_sim.rules.ir import sense_ir
from fb_sim.rules.kinematics import arc_move
from fb_sim.rules.light import sense_light
from fb_sim.rules.network import network_outputs
from fb_sim.rules.scoring import reach_lights
from fb_sim.rules.world import World, cell_of, default_rover, world_for


# As the kernel (fb_sim.fast._steps): without numba's reference counting, which would cost more
# than the rules themselves; so these loops allocate nothing.
@njit(cache=False, nogil=True, _nrt=False)
def _sense(
    w: World,
    poses: np.ndarray,
    lit: np.ndarray,
    inputs: np.ndarray,
    which: int,
    scratch: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray],
) -> float:
    """Sense at every pose (P, 3) into inputs (P, 16): which 0 IR, 1 light. -> a checksum."""
    n_ir = w.ir_angles.shape[0]
    t_lo, t_hi, state, order, cand, no_ranges = scratch
    total = 0.0
    for p in range(poses.shape[0]):
        x, y, th = poses[p, 0], poses[p, 1], poses[p, 2]
        c, s = math.cos(th), math.sin(th)
        if which == 0:
            total += sense_ir(w, x, y, th, c, s, False, inputs[p, :n_ir], t_lo, t_hi, state)
        else:
            sense_light(w, x, y, th, c, s, lit, False, inputs[p, n_ir:], no_ranges, order, cand)
            total += inputs[p, n_ir]
    return total


def sense_scratch(
    w: World,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """_sense's work arrays."""
    n_ir, n_lights = w.ir_angles.shape[0], w.lights.shape[0]
    return (
        np.empty(n_ir),
        np.empty(n_ir),
        np.empty(n_ir, dtype=np.int64),
        np.empty(n_lights, dtype=np.int64),
        np.empty(n_lights),
        np.empty(0),
    )


@njit(cache=False, nogil=True, _nrt=False)
def _trig(poses: np.ndarray) -> float:
    """cos and sin of every pose's heading (what _sense adds to the kernel's work)."""
    total = 0.0
    for p in range(poses.shape[0]):
        total += math.cos(poses[p, 2]) + math.sin(poses[p, 2])
    return total


@njit(cache=False, nogil=True, _nrt=False)
def _network(genomes: np.ndarray, steps: int, inputs: np.ndarray) -> float:
    """Each genome's outputs for the inputs at its poses (genome g: rows g*steps...)."""
    total = 0.0
    for g in range(genomes.shape[0]):
        for k in range(steps):
            left, right = network_outputs(genomes[g], inputs[g * steps + k])
            total += left - right
    return total


@njit(cache=False, nogil=True, _nrt=False)
def _move(
    w: World, poses: np.ndarray, speeds: np.ndarray, lit: np.ndarray, lit_now: np.ndarray
) -> float:
    """The move from every pose, then the collision test and reach_lights at the pose reached."""
    total = 0.0
    for p in range(poses.shape[0]):
        x, y, th, c, s = arc_move(
            poses[p, 0],
            poses[p, 1],
            poses[p, 2],
            speeds[p, 0],
            speeds[p, 1],
            w.wheelbase,
            w.step_duration,
        )
        cell = cell_of(x, y, w.gx0, w.gy0, w.inv_near, w.nx, w.ny)
        if touches_wall(w.walls, w.col_start, w.col_items, cell, w.radius, x, y):
            total += 1.0
        for i in range(lit.shape[0]):
            lit_now[i] = lit[i]
        reached, finished, nxt, q = reach_lights(
            w.lights, w.radius, w.reach_q, w.is_source, x, y, lit_now, 0
        )
        total += x + th + c + s + reached + nxt + finished + (q if q < np.inf else 0.0)
    return total


def timed(function, *args, repeat: int = 9) -> float:
    """Least wall seconds of `repeat` calls (after one call that compiles)."""
    function(*args)
    best = math.inf
    for _ in range(repeat):
        started = time.perf_counter()
        function(*args)
        best = min(best, time.perf_counter() - started)
    return best


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--task", default="T1")
    parser.add_argument("--genomes", type=int, default=430)
    args = parser.parse_args()
    warm_up()
    numba.set_num_threads(1)
    arena = load_arena()
    task = arena.task(args.task)
    world = world_for(arena, task, default_rover())
    candidates = random_genomes(4000, np.random.default_rng(1))
    survivors = surviving_genomes(arena, args.task, candidates)
    genomes = np.ascontiguousarray(
        np.resize(survivors, (args.genomes, survivors.shape[1]))
    )  # the survivors, repeated
    steps = arena.max_steps
    print(
        f"{len(survivors)} of 4000 random genomes live all {steps} steps of {args.task}; "
        f"{len(genomes)} episodes, one thread"
    )

    kernel = timed(lambda: run_batch(world, genomes, False))
    _, out_i, traj = run_batch(world, genomes, True)
    computed = int(out_i[:, 3].sum())
    assert traj is not None
    poses = np.ascontiguousarray(traj[:, :steps].reshape(-1, 3))
    # wheel speeds for the move: random ones (its cost hardly depends on them)
    rng = np.random.default_rng(2)
    speeds = rng.uniform(-world.max_wheel_speed, world.max_wheel_speed, (len(poses), 2))
    lit = np.zeros(world.lights.shape[0], dtype=np.bool_)
    lit[:] = task.kind == "source"
    lit[0] = True
    inputs = np.zeros((len(poses), world.ir_angles.shape[0] + world.light_angles.shape[0]))

    scratch = sense_scratch(world)
    trig = timed(_trig, poses)  # the kernel carries the heading's cos, sin from the move
    stages = {
        "IR": timed(_sense, world, poses, lit, inputs, 0, scratch) - trig,
        "light": timed(_sense, world, poses, lit, inputs, 1, scratch) - trig,
        "network": timed(_network, genomes, steps, inputs),
        "move, collision, lights": timed(_move, world, poses, speeds, lit, lit.copy()),
    }
    total = sum(stages.values())
    per = 1e9 / len(poses)
    print(
        f"whole kernel: {kernel * 1e9 / computed:6.1f} ns per rover-step "
        f"({computed / kernel / 1e6:.2f} M rover-steps/s, {computed} steps computed)"
    )
    for name, seconds in stages.items():
        print(f"  {name:24s} {seconds * per:6.1f} ns  {100 * seconds / total:4.0f} %")
    print(
        f"  {'stages alone, summed':24s} {total * per:6.1f} ns "
        f"(the kernel: {kernel / total * len(poses) / computed:.2f} of it per step)"
    )
    # the kernel's interleaving: LANES episodes per thread (the results do not depend on it)
    lanes_time = {}
    expected = None
    for lanes in (1, 2, 4, 8):
        traj_out = np.empty((1, 1, 3))
        out_f = np.empty((len(genomes), 3))
        out_i = np.empty((len(genomes), 5), dtype=np.int64)
        lanes_time[lanes] = timed(
            _run_batch,
            genomes,
            world,
            False,
            False,
            traj_out,
            out_f,
            out_i,
            1,
            lanes,
            False,
            no_cut_table(world),
        )
        if expected is None:
            expected = (out_f.copy(), out_i.copy())
        assert np.array_equal(out_f, expected[0]) and np.array_equal(out_i, expected[1])
    print(
        f"the kernel with 1, 2, 4, 8 lanes (fast.LANES = {LANES}): "
        + ", ".join(f"{t * 1e9 / computed:.1f}" for t in lanes_time.values())
        + " ns per rover-step, the same results"
    )


if __name__ == "__main__":
    main()
