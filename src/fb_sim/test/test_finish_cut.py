"""The finish cut (fb_sim.finish_cut): target times bit-identical with and without it on every
target task, the cut never firing on an episode that finishes, the bound never above the steps a
finishing rover took, and the table below a brute-force shortest path on a grid."""

import dataclasses
import itertools

import numba
import numpy as np
import pytest
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra
from sim_fixtures import box, make_arena

from fb_controller.genome import GENE_LOWER, GENE_UPPER, random_genomes
from fb_sim import engine, finish_cut
from fb_sim.arena import Task, default_arena_path, load_arena
from fb_sim.baselines import HANDS, run_plans
from fb_sim.geometry import point_segment_distances, segments_cross
from fb_sim.rules.world import default_rover, world_for

FAMILY_1 = default_arena_path().with_name("fb-family-1.yaml")
EASY_TRAILS = {  # on the shipped maze, along the bottom corridor and up the niche: rovers finish
    "west": [[0.675, 0.075], [0.525, 0.075], [0.375, 0.075], [0.225, 0.075]],
    "corner": [[0.525, 0.075], [0.225, 0.075], [0.075, 0.075], [0.075, 0.225]],
    "niche": [[0.675, 0.075], [0.675, 0.225], [0.675, 0.375], [0.675, 0.225]],
}


@pytest.fixture(scope="module")
def arenas():
    return {"fb-family-2": load_arena(), "fb-family-1": load_arena(FAMILY_1)}


@pytest.fixture(scope="module")
def finishers(arenas):
    """Genomes evolved a little on the easy "west" trail: random genomes that finish it, and
    mutants of them (most still finish, at other steps; some do not)."""
    arena = arenas["fb-family-2"]
    task = Task("west", "target", np.array(EASY_TRAILS["west"]))
    genomes = random_genomes(12000, np.random.default_rng(11))
    results = engine.evaluate_genomes(arena, task, genomes)
    parents = genomes[results.target_time < 1]
    assert len(parents) >= 100
    rng = np.random.default_rng(12)
    mutants = parents[rng.integers(len(parents), size=1500)]
    mutants = mutants + rng.normal(0.0, 0.15, mutants.shape)
    return np.clip(np.concatenate([parents, mutants]), GENE_LOWER, GENE_UPPER)


def run(arena, task, genomes, cut, record=False):
    """(results, steps computed (N,), the step the cut fired at (N,), 0 if none)."""
    results, counts = engine._evaluate_counts(arena, task, genomes, record, None, False, cut)
    return results, counts[:, 0], counts[:, 1]


def check_cut(arena, task, genomes):
    """Both cuts against the full episodes of one batch: the target time bit for bit, the
    lights with next-light, every cut episode one that does not finish. -> (finishing
    episodes, episodes cut by "finish", the share of computed steps it skipped)."""
    full, computed, never = run(arena, task, genomes, None)
    assert not never.any()
    finishing = full.target_time < 1
    for cut in finish_cut.CUTS:
        cut_short, computed_cut, cut_at = run(arena, task, genomes, cut)
        np.testing.assert_array_equal(cut_short.target_time, full.target_time)
        fired = cut_at > 0
        assert not (fired & finishing).any(), f"{cut} fired on an episode that finishes"
        assert (cut_short.target_time[fired] == 1.0).all()
        # a cut episode stops after the step it fired at, before its uncut end
        np.testing.assert_array_equal(cut_short.steps_survived[fired], cut_at[fired])
        assert (cut_at[fired] < full.steps_survived[fired] + full.crashed[fired]).all()
        unchanged = ~fired
        for name in ("f1", "f2", "lights_reached", "steps_survived", "crashed"):
            np.testing.assert_array_equal(
                getattr(cut_short, name)[unchanged], getattr(full, name)[unchanged]
            )
        if cut == "next-light":
            np.testing.assert_array_equal(cut_short.lights_reached, full.lights_reached)
        else:
            finish_fired, skipped = fired, 1.0 - computed_cut.sum() / computed.sum()
    return finishing, finish_fired, skipped


@pytest.mark.parametrize("family", ["fb-family-2", "fb-family-1"])
def test_target_time_is_the_same_with_the_cut_on_every_target_task(arenas, finishers, family):
    arena = arenas[family]
    for name, task in arena.tasks.items():
        if task.is_source:
            continue
        for seed in range(3):
            genomes = random_genomes(1500, np.random.default_rng([seed, 7]))
            _, fired, skipped = check_cut(arena, name, genomes)
            assert fired.mean() > 0.2 and skipped > 0.1, (name, seed)
        check_cut(arena, name, finishers)


@pytest.mark.parametrize("trail", sorted(EASY_TRAILS))
@pytest.mark.parametrize("quantile", [None, 0.5, 0.2])
def test_the_cut_never_fires_on_an_episode_that_finishes(arenas, finishers, trail, quantile):
    """Episodes that finish at many steps up to max_steps, the cut firing on many others; with
    a quantile, max_steps is that quantile of the finish steps of 200-step episodes (many
    episodes then finish within a few steps of the limit)."""
    arena = arenas["fb-family-2"]
    task = Task(trail, "target", np.array(EASY_TRAILS[trail]))
    genomes = np.concatenate([finishers, random_genomes(3000, np.random.default_rng(13))])
    if quantile is not None:
        times = engine.evaluate_genomes(arena, task, genomes).target_time
        limit = int(np.quantile(np.round(times[times < 1] * arena.max_steps), quantile))
        arena = dataclasses.replace(arena, max_steps=limit)
    finishing, fired, _ = check_cut(arena, task, genomes)
    assert finishing.sum() >= 5 and fired.sum() >= 100


def reach_steps(path, lights, radius):
    """Replay a target episode's lights along path (S + 1, 2): the step each trail light was
    reached (the rule of rules.scoring: the lit one, within the radius), (L,) (-1 if never)."""
    reached = np.full(len(lights), -1)
    lit = 0
    for k in range(1, len(path)):
        dx, dy = lights[lit] - path[k]
        if np.sqrt(dx * dx + dy * dy) <= radius:
            reached[lit] = k
            lit += 1
            if lit == len(lights):
                break
    return reached


def assert_bound_holds(arena, task, paths, finish_steps):
    """For each finishing path (S + 1, 2) and every step k before its finish: k + the finish
    table's steps <= the finish step, k + the next-light table's <= the step reaching the lit
    light. -> the finish bound's steps after step 1, per path."""
    world = world_for(arena, task, default_rover())
    tables = {cut: finish_cut.cut_table(world, cut) for cut in finish_cut.CUTS}
    first = []
    for path, finish in zip(paths, finish_steps, strict=True):
        reached = reach_steps(path, task.lights, world.radius)
        assert reached[-1] == finish
        k = np.arange(1, finish)
        lit = np.searchsorted(reached, k, side="right")  # the light lit after step k
        for cut, table in tables.items():
            need = finish_cut.remaining_steps(table, path[1:finish], lit)
            assert (need >= 1).all()
            deadline = finish if cut == "finish" else reached[lit]
            assert (k + need <= deadline).all(), (cut, (deadline - k - need).min())
            if cut == "finish":
                first.append(need[0])
    return np.array(first)


def test_the_bound_holds_along_genomes_finishing_paths(arenas, finishers):
    arena = arenas["fb-family-2"]
    for trail, lights in EASY_TRAILS.items():
        task = Task(trail, "target", np.array(lights))
        results = engine.evaluate_genomes(arena, task, finishers, record_trajectories=True)
        done = np.flatnonzero(results.target_time < 1)
        assert len(done) >= 5
        finish = np.round(results.target_time[done] * arena.max_steps).astype(int)
        assert_bound_holds(arena, task, results.trajectories[done, :, :2], finish)


@pytest.mark.parametrize("family", ["fb-family-2", "fb-family-1"])
def test_the_bound_holds_along_the_wall_followers_paths(arenas, family):
    """The hand-written wall follower finishes every shipped trail under some plans of hands."""
    arena = arenas[family]
    plans = list(itertools.product(HANDS, repeat=4))
    for name, task in arena.tasks.items():
        if task.is_source:
            continue
        results = run_plans(arena, name, plans)
        done = np.flatnonzero(results.target_time < 1)
        assert len(done) >= 1, name
        finish = np.round(results.target_time[done] * arena.max_steps).astype(int)
        first = assert_bound_holds(arena, task, results.trajectories[done, :, :2], finish)
        assert first.min() >= 40, name  # the bound says something: the trails are long


def segment_clearance(a, b, walls):
    """Distance from each segment a -> b (E, 2) to the nearest wall (W, 4), (E,)."""
    ends = np.minimum(point_segment_distances(a, walls), point_segment_distances(b, walls))
    moving = (a != b).any(axis=1)  # a segment of length 0 is its end
    edges = np.concatenate([a, b], axis=1)[moving]
    wall_ends = np.concatenate([walls[:, :2], walls[:, 2:]])
    to_ends = point_segment_distances(wall_ends, edges).reshape(2, len(walls), -1).min(axis=0)
    gap = ends.copy()
    gap[moving] = np.minimum(ends[moving], to_ends.T)
    gap[segments_cross(a, b, walls)] = 0.0
    return gap.min(axis=1)


def test_the_table_is_below_a_grid_shortest_path():
    """A small maze: from every cell centre of the table's grid, the table's geodesic to each
    light is at most the shortest path over the cell centres (16 neighbours each) whose
    segments keep rho from every wall, and close to it; its steps are below that path's."""
    walls = [*box(0.0, 0.0, 0.4, 0.3), [0.2, 0.0, 0.2, 0.2], [0.1, 0.3, 0.1, 0.2]]
    walls += [[0.3, 0.12, 0.34, 0.08]]  # slanted
    trail = [[0.1, 0.1], [0.3, 0.2], [0.35, 0.04], [0.05, 0.25]]
    arena = make_arena(
        walls=walls,
        tasks={"T": {"kind": "target", "trail": trail}},
        start=(0.05, 0.05, 0.0),
    )
    world = world_for(arena, arena.task("T"), default_rover())
    bounds = finish_cut.build_finish_bounds(world)
    cell, nx, ny = bounds.cell, bounds.nx, bounds.ny
    ix, iy = np.meshgrid(np.arange(nx), np.arange(ny))
    centres = np.stack(
        [bounds.gx0 + (ix.ravel() + 0.5) * cell, bounds.gy0 + (iy.ravel() + 0.5) * cell], 1
    )
    lights = np.array(trail)
    nodes = np.concatenate([centres, lights])
    wall_rows = np.array(walls, dtype=float)
    free = point_segment_distances(nodes, wall_rows).min(axis=1) >= bounds.rho
    free[-len(lights) :] = True
    rows, cols, lengths = [], [], []
    offsets = [(1, 0), (0, 1), (1, 1), (1, -1), (2, 1), (1, 2), (2, -1), (1, -2)]
    for dx, dy in offsets:
        yy, xx = np.meshgrid(
            np.arange(max(0, -dy), min(ny, ny - dy)),
            np.arange(max(0, -dx), min(nx, nx - dx)),
            indexing="ij",
        )
        rows.append((yy * nx + xx).ravel())
        cols.append(((yy + dy) * nx + xx + dx).ravel())
    # each light joined to the centres around it
    near = np.flatnonzero(
        (np.abs(centres[:, None, :] - lights[None]) <= 2 * cell).all(axis=2).any(axis=1)
    )
    for j in range(len(lights)):
        rows.append(near)
        cols.append(np.full(len(near), nx * ny + j))
    a, b = np.concatenate(rows), np.concatenate(cols)
    keep = free[a] & free[b]
    a, b = a[keep], b[keep]
    keep = segment_clearance(nodes[a], nodes[b], wall_rows) >= bounds.rho
    a, b = a[keep], b[keep]
    lengths = np.sqrt(((nodes[a] - nodes[b]) ** 2).sum(axis=1))
    graph = coo_matrix((lengths, (a, b)), shape=(len(nodes), len(nodes))).tocsr()
    grid = dijkstra(graph, directed=False, indices=nx * ny + np.arange(len(lights)))
    grid = grid[:, : nx * ny]
    table = bounds.geodesic[:, : nx * ny]
    both = np.isfinite(grid) & np.isfinite(table)
    assert both.sum() > 0.5 * np.isfinite(grid).sum() > 1000
    assert (table[both] <= grid[both] + 1e-9).all()
    far = both & (grid > 0.1)
    assert np.median(table[far] / grid[far]) > 0.95
    assert (table[far] / grid[far]).min() > 0.8
    # a cell behind the middle wall: the table goes round it
    straight = np.sqrt(((centres[:, None, :] - lights[None]) ** 2).sum(axis=2)).T
    assert (table[both] > straight[both] + 0.1).any()
    # steps: below what the grid path of a pose at the cell centre needs
    steps = np.maximum(1, np.ceil((grid - bounds.reach) / bounds.step))
    need = bounds.next_light[:, : nx * ny]
    assert (need[both] <= steps[both]).all()
    assert (need[both] >= steps[both] - 2).mean() > 0.9


def test_a_step_moves_at_most_the_tables_step_and_poses_keep_clear(arenas):
    """What the proof takes from the rules: a step moves the centre at most S, every pose of a
    running episode is farther than the radius from the walls, and the segment between two
    such poses keeps rho."""
    arena = arenas["fb-family-2"]
    world = world_for(arena, arena.task("T1"), default_rover())
    bounds = finish_cut.finish_bounds(world)
    genomes = random_genomes(400, np.random.default_rng(17))
    results = engine.evaluate_genomes(arena, "T1", genomes, record_trajectories=True)
    path = results.trajectories[:, :, :2]
    moves = np.sqrt((np.diff(path, axis=1) ** 2).sum(axis=2))
    assert moves.max() <= bounds.step and moves.max() > 0.99 * bounds.step
    lived = results.steps_survived
    for i in range(len(genomes)):
        poses = path[i, 1 : lived[i] + 1]
        if len(poses) < 2:
            continue
        assert point_segment_distances(poses, arena.walls).min() > world.radius
        clear = segment_clearance(poses[:-1], poses[1:], arena.walls)
        assert clear.min() >= bounds.rho


def test_obstacles_lie_in_their_walls_capsules_and_clear_of_the_lights(arenas):
    near_wall = make_arena(  # a light 4.5 cm from a wall: that wall's obstacle is made thinner
        walls=[*box(0.0, 0.0, 0.5, 0.5), [0.25, 0.0, 0.25, 0.3]],
        tasks={
            "T": {"kind": "target", "trail": [[0.295, 0.2], [0.4, 0.4], [0.1, 0.4], [0.1, 0.1]]}
        },
    )
    cases = [(a, name) for a in arenas.values() for name in a.tasks if not a.tasks[name].is_source]
    thinner = 0
    for arena, name in [*cases, (near_wall, "T")]:
        world = world_for(arena, arena.task(name), default_rover())
        b = finish_cut.finish_bounds(world)
        assert 0.02 < b.rho < world.radius
        for p in range(len(b.polygon_wall)):
            vertices = b.polygons[b.polygon_start[p] : b.polygon_start[p + 1]]
            wall = arena.walls[b.polygon_wall[p]][np.newaxis]
            distance = point_segment_distances(vertices, wall)[:, 0]
            assert (distance <= b.polygon_radius[p] + 1e-12).all()
            assert b.polygon_radius[p] <= b.rho
            thinner += b.polygon_radius[p] < b.rho
            edges = np.concatenate([vertices, np.roll(vertices, -1, axis=0)], axis=1)
            to_edges = point_segment_distances(arena.task(name).lights, edges).min(axis=1)
            assert (to_edges > b.reach).all()
            # counter-clockwise and convex: every vertex left of every edge
            d = np.roll(vertices, -1, axis=0) - vertices
            rel = vertices[None, :, :] - vertices[:, None, :]
            assert (d[:, 0:1] * rel[:, :, 1] - d[:, 1:2] * rel[:, :, 0] >= -1e-12).all()
        assert len(b.polygon_wall) == len(arena.walls)
    assert thinner >= 1


def test_bad_cuts_and_the_source_task(arenas):
    arena = arenas["fb-family-2"]
    genomes = random_genomes(50, np.random.default_rng(19))
    with pytest.raises(ValueError, match="cut must be None or one of finish, next-light"):
        engine.evaluate_genomes(arena, "T1", genomes, cut="fast")
    full = engine.evaluate_genomes(arena, "source", genomes)
    for cut in finish_cut.CUTS:
        cut_short = engine.evaluate_genomes(arena, "source", genomes, cut=cut)
        for name in ("f1", "f2", "target_time", "lights_reached", "steps_survived", "crashed"):
            np.testing.assert_array_equal(getattr(cut_short, name), getattr(full, name))
    world = world_for(arena, arena.task("source"), default_rover())
    with pytest.raises(ValueError, match="target task"):
        finish_cut.build_finish_bounds(world)


def test_outside_the_grid_and_inside_an_obstacle_nothing_is_known(arenas):
    arena = arenas["fb-family-2"]
    world = world_for(arena, arena.task("T3"), default_rover())
    table = finish_cut.cut_table(world, "finish")
    points = np.array([[5.0, 5.0], [-1.0, 0.3], [0.45, 0.45], [0.3, 0.22], [0.33, 0.22]])
    need = finish_cut.remaining_steps(table, points, np.zeros(5, dtype=int))
    np.testing.assert_array_equal(need[:4], 0)  # outside the grid; on walls
    assert need[4] > 10  # 3 cm from a wall: a pose can be there


def test_a_light_no_path_reaches_cuts_every_episode_at_once():
    """The trail's last light inside a closed room: no episode can finish; each is cut after
    its first step (unless it crashed in it)."""
    room = box(0.3, 0.3, 0.45, 0.45)
    arena = make_arena(
        walls=box(0.0, 0.0, 0.6, 0.6) + room,
        tasks={
            "T": {"kind": "target", "trail": [[0.1, 0.1], [0.2, 0.5], [0.5, 0.2], [0.375, 0.375]]}
        },
        start=(0.15, 0.15, 0.0),
    )
    genomes = random_genomes(300, np.random.default_rng(23))
    full, _, _ = run(arena, "T", genomes, None)
    cut_short, computed, cut_at = run(arena, "T", genomes, "finish")
    np.testing.assert_array_equal(cut_short.target_time, full.target_time)
    assert (full.target_time == 1.0).all()
    crashed_first = full.crashed & (full.steps_survived == 0)
    np.testing.assert_array_equal(cut_at[~crashed_first], 1)
    np.testing.assert_array_equal(computed, 1)
    # next-light: the first light can be reached, so that cut waits
    _, _, next_cut = run(arena, "T", genomes, "next-light")
    assert (next_cut[~crashed_first] != 1).any()


def test_tables_are_deterministic(arenas):
    arena = arenas["fb-family-1"]
    world = world_for(arena, arena.task("T4"), default_rover())
    threads = numba.get_num_threads()
    first = finish_cut.build_finish_bounds(world)
    try:
        numba.set_num_threads(1)
        again = finish_cut.build_finish_bounds(world)
    finally:
        numba.set_num_threads(threads)
    for field in dataclasses.fields(first):
        a, b = getattr(first, field.name), getattr(again, field.name)
        assert np.array_equal(a, b, equal_nan=np.asarray(a).dtype.kind == "f"), field.name
    table = finish_cut.cut_table(world, "finish")
    assert table is finish_cut.cut_table(world, "finish")  # cached
    known = first.next_light > 0
    tail = np.cumsum(first.legs[::-1])[::-1]
    tail = np.append(tail, 0)
    expected = np.minimum(first.next_light + tail[:, np.newaxis], finish_cut.UNREACHABLE)
    np.testing.assert_array_equal(table.need[known], expected[known])
    np.testing.assert_array_equal(table.need[~known], 0)
    # cells no path joins to the trail (inside the maze's solid blocks, beyond its frame)
    assert (first.next_light == finish_cut.UNREACHABLE).any()
