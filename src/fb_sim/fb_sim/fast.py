"""The batched evaluation: one episode per genome, every step in compiled code, many at once.

    run_batch(world, genomes, record, exact_only, cut=None) -> (out_f, out_i, trajectories)

is what `fb_sim.engine.evaluate_genomes` runs; the rules are fb_sim.rules' functions of one
rover, and this module only schedules them. `warm_up()` compiles the kernels, or loads them
from numba's on-disk cache (__pycache__ beside the modules, or numba's user cache directory
when that is read-only): tens of seconds the first time, well under a second after.

How it runs: the genomes are shared out to the threads (prange over numba's threads, one shared
atomic counter, so the threads finish together however unequal the episodes); each thread runs
LANES episodes interleaved, stage by stage (IR, light, network, the move with its collision,
lights and scores), because one episode alone is one long chain of dependent operations and
the CPU can overlap independent lanes. An episode that ends (crash, finish, max_steps) frees its
lane at once; a rover that has come to rest (the same pose after a step, no light reached:
every later step is the same step) has its episode completed by adding that step's F1 and F2
terms once per remaining step, as the oracle's sums do. The heading's (cos, sin) is carried from
one step's arc to the next step's sensing (fb_sim.rules.kinematics.arc_move).

With cut="finish" (or "next-light") a target episode also ends after a step at which its rover
provably cannot light the trail's last light (or its next light) within max_steps: one lookup
in fb_sim.finish_cut's table per step. The target time (and with "next-light" the lights
reached) is the same as without the cut; F1, F2 and the steps survived are those of the steps
run.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from typing import TYPE_CHECKING, cast

import numba
import numpy as np
from llvmlite import ir
from numba import njit, prange, types
from numba.extending import intrinsic

from fb_common import detmath
from fb_common.drive import NETWORK_OUTPUT_UNIT
from fb_controller.genome import GENOME_LENGTH
from fb_sim.finish_cut import CutTable, cut_table, no_cut_table, validate_cut
from fb_sim.rules.ir import sense_ir
from fb_sim.rules.light import sense_light
from fb_sim.rules.network import network_outputs
from fb_sim.rules.step import (
    Rovers,
    Scratch,
    move_rover,
    new_rovers,
    new_scratch,
    settle_rover,
    start_rover,
)
from fb_sim.rules.world import World, cell_of

if TYPE_CHECKING:
    from numba.core.base import BaseContext
    from numba.core.typing.context import BaseContext as TypingContext
    from numba.core.typing.templates import Signature

LANES = 4
"""Episodes run interleaved in each thread."""


@intrinsic
def _atomic_take_next(
    typingctx: TypingContext, counter: types.Type
) -> tuple[Signature, Callable[..., ir.Value]]:  # pragma: no cover - compiled
    """Atomically counter[0] += 1, returning the old value (threads share out the genomes)."""
    sig = types.int64(counter)

    def codegen(
        context: BaseContext, builder: ir.IRBuilder, signature: Signature, args: list[ir.Value]
    ) -> ir.Value:
        # numba's lowering context (make_array) is not annotated
        array = context.make_array(signature.args[0])(context, builder, args[0])  # type: ignore[no-untyped-call]
        one = ir.Constant(ir.IntType(64), 1)
        return builder.atomic_rmw("add", array.data, one, "monotonic")

    return sig, codegen


# _atomic_take_next as compiled code calls it: numba's stubs type a call from Python (which
# raises), with the typing function's parameters
_take_next = cast("Callable[[np.ndarray], int]", _atomic_take_next)


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _same(a: float, b: float) -> bool:  # pragma: no cover - compiled
    """a and b are the same float, zeros' signs included."""
    return a == b and (a != 0.0 or math.copysign(1.0, a) == math.copysign(1.0, b))


@njit(cache=True, nogil=True, error_model="numpy")
def _lanes(  # pragma: no cover - compiled
    counter: np.ndarray,
    n_lanes: int,
    genomes: np.ndarray,
    w: World,
    record: bool,
    exact_only: bool,
    traj: np.ndarray,
    out_f: np.ndarray,
    out_i: np.ndarray,
    cut_on: bool,
    cut: CutTable,
) -> None:
    """One thread's work: episodes n_lanes at a time, each lane taking the next genome not yet
    taken by any thread (counter[0]) as soon as its episode ends. Each step runs stage by stage
    over the lanes, so that their independent work overlaps in the CPU. cut_on: end an episode
    when `cut` (fb_sim.finish_cut) proves that it cannot finish."""
    G = n_lanes
    r = new_rovers(w, G)
    scratch = new_scratch(w)
    n_in = w.ir_angles.shape[0] + w.light_angles.shape[0]
    lanes = np.zeros((G, 7))  # per lane: cos, sin of the heading, ir_max, f1, the last pose
    gid = np.full(G, -1, dtype=np.int64)
    active = np.zeros(G, dtype=np.bool_)
    inputs = np.zeros((G, n_in))
    outputs = np.zeros((G, 2))
    _steps(
        counter,
        G,
        genomes,
        w,
        record,
        exact_only,
        traj,
        out_f,
        out_i,
        cut_on,
        cut,
        r,
        scratch,
        lanes,
        inputs,
        outputs,
        gid,
        active,
    )


# numba's stubs lack the private option _nrt
@njit(cache=True, nogil=True, error_model="numpy", _nrt=False)  # type: ignore[call-overload, untyped-decorator]
def _steps(  # pragma: no cover - compiled
    counter: np.ndarray,
    G: int,
    genomes: np.ndarray,
    w: World,
    record: bool,
    exact_only: bool,
    traj: np.ndarray,
    out_f: np.ndarray,
    out_i: np.ndarray,
    cut_on: bool,
    cut: CutTable,
    r: Rovers,
    scratch: Scratch,
    lanes: np.ndarray,
    inputs: np.ndarray,
    outputs: np.ndarray,
    gid: np.ndarray,
    active: np.ndarray,
) -> None:
    """_lanes' loop. Compiled without numba's reference counting (_nrt=False: it allocates
    nothing, and every array it touches lives in the caller): counting the references of the
    arrays the inlined rule functions take, an atomic operation or at least a call each time,
    cost about half the time of a step."""
    n = genomes.shape[0]
    max_steps = w.max_steps
    is_source = w.is_source
    x0, y0, theta0 = w.x0, w.y0, w.theta0
    n_ir = w.ir_angles.shape[0]
    pose = r.pose
    lights_on = r.lights_on
    next_light = r.next_light
    steps = r.steps
    done = r.done
    crashed = r.crashed
    finished = r.finished
    lights_reached = r.lights_reached
    f1_sum = r.f1_sum
    f2_sum = r.f2_sum
    finish_step = r.finish_step
    t_lo, t_hi, state, order, cand = (
        scratch.t_lo,
        scratch.t_hi,
        scratch.state,
        scratch.order,
        scratch.cand,
    )
    no_ranges = lanes[0, :0]
    cs = lanes[:, 0]
    ss = lanes[:, 1]
    ir_max = lanes[:, 2]
    f1_now = lanes[:, 3]
    old_pose = lanes[:, 4:]
    out_l = outputs[:, 0]
    out_r = outputs[:, 1]
    cut_need = cut.need
    cut_x0, cut_y0, cut_inv, cut_nx, cut_ny = cut.gx0, cut.gy0, cut.inv, cut.nx, cut.ny
    sin0, cos0 = detmath.sincos(theta0)

    n_active = 0
    drained = False  # no genome left to take
    while True:
        # ---- idle lanes take the next genomes
        for lane in range(G):
            if active[lane] or drained:
                continue
            g = _take_next(counter)
            if g >= n:
                drained = True
                break
            gid[lane] = g
            active[lane] = True
            n_active += 1
            start_rover(w, r, lane)
            cs[lane] = cos0
            ss[lane] = sin0
            if record:
                traj[g, 0, 0] = x0
                traj[g, 0, 1] = y0
                traj[g, 0, 2] = theta0
        if n_active == 0:
            break

        # ---- sense: IR, then light
        for lane in range(G):
            if active[lane]:
                ir_max[lane] = sense_ir(
                    w,
                    pose[lane, 0],
                    pose[lane, 1],
                    pose[lane, 2],
                    cs[lane],
                    ss[lane],
                    exact_only,
                    inputs[lane, :n_ir],
                    t_lo,
                    t_hi,
                    state,
                )
        for lane in range(G):
            if active[lane]:
                sense_light(
                    w,
                    pose[lane, 0],
                    pose[lane, 1],
                    pose[lane, 2],
                    cs[lane],
                    ss[lane],
                    lights_on[lane],
                    exact_only,
                    inputs[lane, n_ir:],
                    no_ranges,
                    order,
                    cand,
                )

        # ---- the network
        for lane in range(G):
            if active[lane]:
                out_l[lane], out_r[lane] = network_outputs(genomes[gid[lane]], inputs[lane])

        # ---- the move
        for lane in range(G):
            if active[lane]:
                old_pose[lane, 0] = pose[lane, 0]
                old_pose[lane, 1] = pose[lane, 1]
                old_pose[lane, 2] = pose[lane, 2]
                cs[lane], ss[lane], f1_now[lane] = move_rover(
                    w,
                    r,
                    lane,
                    out_l[lane] * NETWORK_OUTPUT_UNIT,
                    out_r[lane] * NETWORK_OUTPUT_UNIT,
                    ir_max[lane],
                )

        # ---- collision, lights, scores, the end; an ended lane takes the next genome
        for lane in range(G):
            if not active[lane]:
                continue
            g = gid[lane]
            f1 = f1_now[lane]
            f2, reached = settle_rover(w, r, lane, f1)
            x = pose[lane, 0]
            y = pose[lane, 1]
            th = pose[lane, 2]
            step = steps[lane]
            simulated = step
            if record:
                traj[g, step, 0] = x
                traj[g, step, 1] = y
                traj[g, step, 2] = th
            if (
                not done[lane]
                and not reached
                and _same(x, old_pose[lane, 0])
                and _same(y, old_pose[lane, 1])
                and _same(th, old_pose[lane, 2])
            ):
                # at rest: every later step is this step again (same state, same terms)
                f1s = f1_sum[lane]
                f2s = f2_sum[lane]
                while step < max_steps:
                    step += 1
                    f1s += f1
                    f2s += f2
                f1_sum[lane] = f1s
                f2_sum[lane] = f2s
                steps[lane] = step
                done[lane] = True
            cut_at = 0
            if cut_on and not done[lane] and next_light[lane] >= 0:
                # the least steps still needed (fb_sim.finish_cut): past max_steps, the episode
                # cannot finish (or reach its next light)
                cell = cell_of(x, y, cut_x0, cut_y0, cut_inv, cut_nx, cut_ny)
                if step + cut_need[next_light[lane], cell] > max_steps:
                    done[lane] = True
                    cut_at = step
            if not done[lane]:
                continue
            # ---- the episode's results; the lane is free for the next genome
            if record:
                for k in range(simulated + 1, max_steps + 1):
                    traj[g, k, 0] = x
                    traj[g, k, 1] = y
                    traj[g, k, 2] = th
            out_f[g, 0] = f1_sum[lane] / max_steps
            out_f[g, 1] = f2_sum[lane] / max_steps
            if finished[lane] and not is_source:
                out_f[g, 2] = finish_step[lane] / max_steps
            else:
                out_f[g, 2] = 1.0
            out_i[g, 0] = lights_reached[lane]
            out_i[g, 1] = step - (1 if crashed[lane] else 0)
            out_i[g, 2] = 1 if crashed[lane] else 0
            out_i[g, 3] = simulated
            out_i[g, 4] = cut_at
            active[lane] = False
            n_active -= 1


@njit(cache=True, parallel=True, error_model="numpy")
def _run_batch(  # pragma: no cover - compiled
    genomes: np.ndarray,
    w: World,
    record: bool,
    exact_only: bool,
    traj: np.ndarray,
    out_f: np.ndarray,
    out_i: np.ndarray,
    n_threads: int,
    n_lanes: int,
    cut_on: bool,
    cut: CutTable,
) -> None:
    # the threads take genomes one at a time from a shared counter, so they finish together
    # however unequal the episodes (each genome's numbers do not depend on which thread ran it)
    counter = np.zeros(1, dtype=np.int64)
    for _ in prange(n_threads):
        _lanes(counter, n_lanes, genomes, w, record, exact_only, traj, out_f, out_i, cut_on, cut)


def run_batch(
    world: World,
    genomes: np.ndarray,
    record: bool,
    exact_only: bool = False,
    cut: str | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
    """One episode per genome (N, 55) (validated, C-contiguous float64) in `world`:
    (out_f (N, 3): F1, F2, target time; out_i (N, 5) int: lights reached, steps survived,
    crashed, steps computed (an episode at rest repeats its last step without computing it),
    the step after which the cut ended the episode (0: not cut); trajectories
    (N, max_steps + 1, 3) if record, else None). exact_only: no IR or cone shortcut, every
    beam and cone the oracle's way (for tests). cut: None, "finish" or "next-light"
    (fb_sim.finish_cut; nothing is cut on a source task); ValueError for another value."""
    validate_cut(cut)
    n = genomes.shape[0]
    traj = np.empty((n, world.max_steps + 1, 3) if record else (1, 1, 3))
    out_f = np.empty((n, 3))
    out_i = np.empty((n, 5), dtype=np.int64)
    threads = max(1, min(numba.get_num_threads(), n))
    cut_on = cut is not None and not world.is_source
    table = cut_table(world, cut) if cut is not None and cut_on else no_cut_table(world)
    _run_batch(
        genomes, world, record, exact_only, traj, out_f, out_i, threads, LANES, cut_on, table
    )
    return out_f, out_i, traj if record else None


def warm_up() -> float:
    """Compile the kernels (or load them from numba's cache) with a tiny arena; seconds taken."""
    from fb_sim.arena import parse_arena
    from fb_sim.engine import BatchEpisode, evaluate_genomes
    from fb_sim.rules.world import default_rover

    start = time.perf_counter()
    rover = default_rover()
    box = [[0.0, 0.0, 0.5, 0.0], [0.5, 0.0, 0.5, 0.5], [0.5, 0.5, 0.0, 0.5], [0.0, 0.5, 0.0, 0.0]]
    arena = parse_arena(
        {
            "name": "warm-up",
            "walls": box,
            "start": {"x": 0.25, "y": 0.25, "theta": 0.0},
            "episode": {"step_duration": 5.0, "max_steps": 3, "light_reward": 50.0},
            "tasks": {
                "source": {"kind": "source", "lights": [[0.1, 0.1]]},
                "target": {
                    "kind": "target",
                    "trail": [[0.1, 0.1], [0.4, 0.1], [0.4, 0.4], [0.1, 0.4]],
                },
            },
        },
        "warm-up",
        rover,
    )
    genomes = np.full((2, GENOME_LENGTH), 0.5)
    for record in (False, True):
        evaluate_genomes(arena, "source", genomes, record_trajectories=record, rover=rover)
    evaluate_genomes(arena, "target", genomes, rover=rover, cut="finish")  # the cut's tables
    episode = BatchEpisode(arena, "source", 1, rover)
    episode.observe()
    episode.advance(np.zeros((1, 2)))
    # the array forms of the elementary functions: the controller node's network, the operators
    detmath.tanh_array(np.zeros(2))
    detmath.power(np.ones(2), 0.5)
    return time.perf_counter() - start


__all__ = ["LANES", "run_batch", "warm_up"]
