"""The acceptance test's source check: the shortest route through all source lights (an exact
open-path TSP over free-space distances) and the wall follower on the source task (every plan of
hands), on hand-made arenas whose answers are known by hand, on fb-family-1 (which fails) and on
the shipped family (which passes)."""

import itertools
import math

import numpy as np
import pytest
from sim_fixtures import box, make_arena

from fb_sim.acceptance import (
    DEFAULT_SOURCE_MIN_LIGHTS,
    DEFAULT_SOURCE_ROUTE_SHARE,
    check_family,
    check_source,
    source_verdict,
)
from fb_sim.acceptance_cli import main
from fb_sim.arena import default_arena_path, load_arena
from fb_sim.baselines import HANDS, hand_written_source, run_plans
from fb_sim.routes import FreeSpace, episode_reach, open_path_tsp, source_route

FAMILY_1 = default_arena_path().with_name("fb-family-1.yaml")


# --------------------------------------------------------------------------- the TSP itself


def brute_force_open_path(d):
    """The shortest open path from point 0 through all others, by trying every order."""
    n = d.shape[0] - 1
    best = (math.inf, ())
    for order in itertools.permutations(range(1, n + 1)):
        points = (0, *order)
        length = sum(d[a, b] for a, b in itertools.pairwise(points))
        best = min(best, (length, order))
    return best


def test_open_path_tsp_on_points_of_a_line_known_by_hand():
    """Start at 0 on a line, points at -1, -3 and +2: left first costs 1 + 2 + 5 = 8, right
    first 2 + 3 + 2 = 7 (the nearest point first is not the optimum)."""
    x = np.array([0.0, -1.0, -3.0, 2.0])
    d = np.abs(x[:, None] - x[None, :])
    length, order = open_path_tsp(d)
    assert length == pytest.approx(7.0)
    assert order == (3, 1, 2)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_open_path_tsp_equals_trying_every_order(seed):
    rng = np.random.default_rng(seed)
    points = rng.random((8, 2))  # start + 7 points; Euclidean, so the triangle rule holds
    d = np.sqrt(((points[:, None] - points[None]) ** 2).sum(axis=2))
    length, order = open_path_tsp(d)
    expected_length, _ = brute_force_open_path(d)
    assert length == pytest.approx(expected_length, abs=1e-12)
    assert sorted(order) == list(range(1, 8))
    assert sum(d[a, b] for a, b in itertools.pairwise((0, *order))) == pytest.approx(length)
    # an asymmetric matrix too (the DP must not assume symmetry)
    asym = d + rng.random(d.shape) * 0.3
    assert open_path_tsp(asym)[0] == pytest.approx(brute_force_open_path(asym)[0], abs=1e-12)


def test_open_path_tsp_refuses_a_bad_matrix():
    with pytest.raises(ValueError, match="square"):
        open_path_tsp(np.zeros((3, 2)))
    with pytest.raises(ValueError, match="square"):
        open_path_tsp(np.zeros((1, 1)))


# --------------------------------------------------------------------------- the route on a map


def corridor(lights, start_x=0.5):
    """A straight corridor 1 m x 15 cm, the start in it facing east, a source task of `lights`
    (x positions on the corridor's centre line)."""
    return make_arena(
        walls=box(0.0, 0.1, 1.0, 0.25),
        start=(start_x, 0.175, 0.0),
        tasks={"source": {"kind": "source", "lights": [[x, 0.175] for x in lights]}},
    )


def test_the_source_route_on_a_corridor_whose_optimum_is_known_by_hand(rover):
    """Start at x = 0.5; lights at 0.4, 0.2 (west) and 0.7 (east). On the 1 cm grid anchored at
    the start, a light is stepped on from 2 cm away along the corridor (the body radius is
    2.75 cm). East first: 0.18 to 0.68, back 0.26 to 0.42, on 0.20 to 0.22: 0.64 m. West first
    (the nearest light first): 0.08 + 0.20 + 0.46 = 0.74 m. The exact optimum is east first."""
    arena = corridor([0.4, 0.2, 0.7])
    space = FreeSpace(arena, rover.radius)
    route = source_route(space, arena)
    assert route.unreachable == ()
    assert route.order == (2, 0, 1)
    assert route.length == pytest.approx(0.64, abs=1e-9)
    # the bound lets a leg leave a light from any point within reach of it: 0.18 to 0.68, 0.26
    # to 0.42, then from 0.38 (the far side of the same light) 0.16 to 0.22: 0.60 m
    assert route.lower_bound == pytest.approx(0.60, abs=1e-9)
    assert len(route.leg_lengths) == 3
    assert sum(route.leg_lengths) == pytest.approx(0.64, abs=1e-9)
    assert route.leg_lengths[0] == pytest.approx(0.18, abs=1e-9)
    # the route's nodes: from the start, consecutive grid neighbours, ending 2 cm from 0.2
    points = space.points[list(route.nodes)]
    assert route.nodes[0] == space.start_node
    steps = np.sqrt((np.diff(points, axis=0) ** 2).sum(axis=1))
    assert steps.max() <= space.step * math.sqrt(2) + 1e-12
    assert steps.sum() == pytest.approx(route.length)
    assert points[-1] == pytest.approx([0.22, 0.175], abs=1e-9)
    # it steps on the lights in that order: first within reach of 0.7, then 0.4, then 0.2
    lights = arena.task("source").lights
    first = [
        int(np.flatnonzero(np.sqrt(((points - light) ** 2).sum(axis=1)) <= rover.radius)[0])
        for light in lights
    ]
    assert first[2] < first[0] < first[1]


def test_the_source_route_goes_around_walls_and_bounds_itself(rover):
    """Two rooms joined by a door: the route must go through the door, so it is longer than the
    straight lines; the lower bound is never above the route found."""
    walls = [*box(0.0, 0.0, 0.6, 0.3), [0.3, 0.0, 0.3, 0.1], [0.3, 0.2, 0.3, 0.3]]
    arena = make_arena(
        walls=walls,
        start=(0.1, 0.15, 0.0),
        tasks={"source": {"kind": "source", "lights": [[0.15, 0.25], [0.45, 0.05], [0.5, 0.25]]}},
    )
    space = FreeSpace(arena, rover.radius)
    route = source_route(space, arena)
    assert route.lower_bound <= route.length + 1e-12
    assert sorted(route.order) == [0, 1, 2]
    assert sum(route.leg_lengths) == pytest.approx(route.length)
    # no order of the three is shorter than the bound, even by straight lines
    lights = arena.task("source").lights
    points = np.vstack([arena.start[:2], lights])
    d = np.sqrt(((points[:, None] - points[None]) ** 2).sum(axis=2)) - 2 * rover.radius
    assert route.length > brute_force_open_path(np.maximum(d, 0))[0]
    # every route node is free and the route passes the door (x = 0.3 at 0.1 < y < 0.2)
    nodes = list(route.nodes)
    assert space.free[nodes].all()
    crossing = [space.points[k] for k in nodes if abs(space.points[k][0] - 0.3) < 0.005]
    assert crossing and all(0.1 < p[1] < 0.2 for p in crossing)


def test_a_walled_in_source_light_is_reported(rover):
    walls = [*box(0.0, 0.0, 0.6, 0.3), *box(0.4, 0.05, 0.55, 0.25)]
    arena = make_arena(
        walls=walls,
        start=(0.1, 0.15, 0.0),
        tasks={"source": {"kind": "source", "lights": [[0.2, 0.15], [0.475, 0.15]]}},
    )
    space = FreeSpace(arena, rover.radius)
    route = source_route(space, arena)
    assert route.unreachable == (1,)
    verdict = source_verdict(arena, route, hand_written_source(arena), rover)
    assert not verdict.passed
    assert "light 2 at (0.475, 0.150) cannot be reached at all" in verdict.reason


# --------------------------------------------------------------------------- the wall follower


def test_the_plan_tree_drives_exactly_the_episodes_of_every_plan(shipped_arena):
    """The source wall follower explores 2^L plans as a tree of forks; on a source task of 6
    of the shipped lights, run all 64 plans in one plain batch and compare: every plan ends
    with the lights of the tree's episode that shares its hands."""
    data_lights = shipped_arena.task("source").lights[:6]
    arena = make_arena(
        walls=shipped_arena.walls.tolist(),
        start=shipped_arena.start,
        tasks={"source": {"kind": "source", "lights": data_lights.tolist()}},
    )
    tree = hand_written_source(arena)
    plans = list(itertools.product(HANDS, repeat=6))
    batch = run_plans(arena, "source", plans)
    assert tree.plans == 64
    assert 2 <= tree.behaviours <= 64
    for plan, lights in zip(plans, batch.lights_reached.tolist(), strict=True):
        shared = [o for o in tree.outcomes if plan[: len(o[0])] == o[0]]
        assert len(shared) == 1, plan  # each plan is driven by exactly one episode of the tree
        assert shared[0][1] == lights, plan
    assert tree.lights == batch.lights_reached.max()
    assert tree.one_hand == {
        hand: int(batch.lights_reached[plans.index((hand,) * 6)]) for hand in HANDS
    }
    assert tree.results.trajectories.shape == (1, arena.max_steps + 1, 3)


def test_the_wall_follower_needs_a_source_task(shipped_arena):
    with pytest.raises(ValueError, match="target task"):
        hand_written_source(shipped_arena, "T1")
    with pytest.raises(ValueError, match="target task"):
        source_route(FreeSpace(shipped_arena, 0.0275), shipped_arena, "T1")


# --------------------------------------------------------------------------- the verdict


def test_the_thresholds_are_the_stated_defaults_and_decide_at_their_edges(shipped_arena, rover):
    assert DEFAULT_SOURCE_ROUTE_SHARE == 0.6
    assert DEFAULT_SOURCE_MIN_LIGHTS == 11
    space = FreeSpace(shipped_arena, rover.radius)
    route = source_route(space, shipped_arena)
    hand = hand_written_source(shipped_arena)
    share = route.length / episode_reach(shipped_arena, rover)
    assert source_verdict(shipped_arena, route, hand, rover, share, hand.lights).passed
    too_long = source_verdict(shipped_arena, route, hand, rover, share - 1e-3, hand.lights)
    assert not too_long.passed and "the route is too long for the episode" in too_long.reason
    too_few = source_verdict(shipped_arena, route, hand, rover, share, hand.lights + 1)
    assert not too_few.passed and "steps on too few lights" in too_few.reason
    assert "route is too long" not in too_few.reason
    # a source task with fewer lights than asked for needs all of them
    verdict = source_verdict(shipped_arena, route, hand, rover, 1.0, 100)
    assert verdict.data["min_controller_lights"] == shipped_arena.task("source").light_count


def test_fb_family_1_fails_the_source_check(rover):
    """The first shipped maze: its shortest route through the 13 source lights is longer than
    60 % of the 5 m an episode covers, and the wall follower misses more than 2 of them."""
    arena = load_arena(FAMILY_1)
    verdict = check_source(arena, rover=rover)
    reach = episode_reach(arena, rover)
    assert reach == pytest.approx(5.0)
    assert not verdict.passed
    data = verdict.data
    assert data["route_length_m"] > DEFAULT_SOURCE_ROUTE_SHARE * reach
    assert data["route_lower_bound_m"] > DEFAULT_SOURCE_ROUTE_SHARE * reach  # no route fits
    assert data["route_lower_bound_m"] <= data["route_length_m"]
    assert sorted(data["route_order"]) == list(range(1, 14))
    assert data["controller_lights"] < DEFAULT_SOURCE_MIN_LIGHTS
    assert "the route is too long for the episode" in verdict.reason
    assert "the wall follower steps on too few lights" in verdict.reason


def test_the_shipped_family_passes_the_source_check(shipped_arena, rover):
    verdict = check_source(shipped_arena, rover=rover)
    assert verdict.passed, verdict.reason
    data = verdict.data
    assert data["lights"] == 13
    assert data["route_share"] <= DEFAULT_SOURCE_ROUTE_SHARE
    assert data["controller_lights"] >= DEFAULT_SOURCE_MIN_LIGHTS
    assert data["route_lower_bound_m"] <= data["route_length_m"]
    assert data["plans"] == 2**13


def test_the_source_check_is_part_of_the_family_verdict(tmp_path, capsys, rover):
    """fb-family-1's trails pass their checks, yet the family fails for its source task; with
    the source check switched off it passes (so the source check alone made it fail)."""
    arena = load_arena(FAMILY_1)
    report = check_family(arena, tasks=["T1"], genomes=200, rover=rover)
    assert all(v.passed for v in report.verdicts["T1"].values())
    assert not report.passed
    assert report.failures() == {"source": ["source"]}
    assert "source check fails: source" in report.summary()
    assert report.to_json()["sources"]["source"]["passed"] is False
    skipped = check_family(arena, tasks=["T1"], genomes=200, rover=rover, source_tasks=())
    assert skipped.passed and skipped.sources == {}
    # the command: exit 1 for the source line; 0 without the source check or with looser limits
    out_json = tmp_path / "f1.json"
    command = ["--arena", str(FAMILY_1), "--tasks", "T1", "--genomes", "200"]
    assert main([*command, "--json", str(out_json)]) == 1
    lines = capsys.readouterr().out.splitlines()
    source_line = next(line for line in lines if line.split()[:2] == ["source", "source"])
    assert " FAIL " in source_line
    assert main([*command, "--source-tasks"]) == 0
    capsys.readouterr()
    assert main([*command, "--source-route-share", "0.95", "--source-min-lights", "9"]) == 0
    capsys.readouterr()


def test_bad_source_tasks_exit_2(capsys):
    assert main(["--source-tasks", "T1", "--genomes", "10"]) == 2
    assert "is a target task" in capsys.readouterr().err
    assert main(["--source-tasks", "nope", "--genomes", "10"]) == 2
    assert "unknown task 'nope'" in capsys.readouterr().err


def test_fb_family_1_is_shipped_byte_for_byte():
    """The first family stays loadable beside the new default, byte for byte the file the
    published results cite."""
    import hashlib

    digest = "bb1ab7be62d9904973ee5aa3f7bbb4ee4f742bd1049a7654ad10d6b49c4a448f"
    assert hashlib.sha256(FAMILY_1.read_bytes()).hexdigest() == digest
    arena = load_arena(FAMILY_1)
    assert arena.name == "fb-family-1" and arena.sha256 == digest
    assert arena.target_task_names == ("T1", "T2", "T3", "T4", "T5", "T6")
