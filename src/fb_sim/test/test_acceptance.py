"""The acceptance command: verdicts with reasons, on a deliberately easy trail, a deliberately
impossible one, a source task that leaves a room uncovered, and the shipped family. (The source
check has its own tests: test_source_check.py.) The tests that edit a maze edit fb-family-1, whose
cells their comments name."""

import json
import math

import numpy as np
import pytest
import yaml

from fb_sim.acceptance import (
    DEFAULT_THRESHOLD,
    ReachFractions,
    bootstrap_passes,
    bootstrap_verdict,
    check_family,
    coverage_verdict,
    task_rng,
)
from fb_sim.acceptance_cli import main
from fb_sim.arena import default_arena_path, load_arena
from fb_sim.baselines import hand_written
from fb_sim.routes import FreeSpace, trail_route

EPISODE = {"step_duration": 5.0, "max_steps": 200, "light_reward": 50.0}


def box(x0, y0, x1, y1):
    """The 4 walls of a closed rectangle."""
    return [[x0, y0, x1, y0], [x1, y0, x1, y1], [x1, y1, x0, y1], [x0, y1, x0, y0]]


def write(tmp_path, data, name="arena.yaml"):
    path = tmp_path / name
    path.write_text(yaml.safe_dump(data))
    return str(path)


FAMILY_1 = default_arena_path().with_name("fb-family-1.yaml")


def family_1_data():
    """fb-family-1 (the first shipped maze) as plain data, to edit."""
    return yaml.safe_load(FAMILY_1.read_text())


def run(capsys, *args):
    """Run the command; (exit code, {(task, check): line}, the whole output)."""
    code = main([str(a) for a in args])
    out = capsys.readouterr().out
    lines = {}
    for line in out.splitlines():
        words = line.split()
        if len(words) >= 3 and words[1] in ("bootstrap", "feasibility", "coverage", "source"):
            lines[(words[0], words[1])] = line
    return code, lines, out


# --------------------------------------------------------------------------- (a) an easy trail


def easy_arena(tmp_path):
    """An open 60 x 30 cm box; the 4 lights in a row straight ahead of the start, 4 cm apart:
    every light is in sight of the one before, a random light-seeker drives through them."""
    trail = [[0.08 + 0.04 * k, 0.15] for k in range(1, 5)]
    data = {
        "name": "easy",
        "walls": box(0.0, 0.0, 0.6, 0.3),
        "start": {"x": 0.08, "y": 0.15, "theta": 0.0},
        "episode": EPISODE,
        "tasks": {
            "source": {"kind": "source", "lights": [[0.3, 0.15]]},
            "E": {"kind": "target", "trail": trail},
        },
    }
    return write(tmp_path, data, "easy.yaml")


def test_an_easy_trail_fails_the_bootstrap_check(tmp_path, capsys):
    out_json = tmp_path / "easy.json"
    code, lines, _ = run(
        capsys, "--arena", easy_arena(tmp_path), "--genomes", 2000, "--json", out_json
    )
    assert code == 1
    line = lines[("E", "bootstrap")]
    assert " FAIL " in line
    assert "random genomes reach 3 lights too often" in line
    assert "the trail does not suffer from the bootstrap problem" in line
    # the failure is for that reason only: the trail is feasible and covered, the source passes
    assert " PASS " in lines[("E", "feasibility")]
    assert " PASS " in lines[("E", "coverage")]
    assert " PASS " in lines[("source", "source")]
    result = json.loads(out_json.read_text())
    assert result["passed"] is False
    bootstrap = result["tasks"]["E"]["bootstrap"]
    assert bootstrap["passed"] is False
    assert bootstrap["fraction"] > 10 / 2000  # often, not by a hair: 10 x the old 1 in 2,000
    assert bootstrap["at_least_counts"][2] == round(bootstrap["fraction"] * 2000)


# --------------------------------------------------------------------------- (b) impossible trails


def test_a_walled_in_light_fails_the_feasibility_check(tmp_path, capsys):
    """fb-family-1 with the top-left narrow room's lower cell closed off by one wall: T1's
    last light (cell c0 r4) sits in a closed 15 x 15 cm box, 7.5 cm from every wall. (That
    family fails the source check whatever its trails do, so the check is left out here.)"""
    data = family_1_data()
    data["walls"].append([0.0, 0.75, 0.15, 0.75])
    out_json = tmp_path / "walled.json"
    code, lines, _ = run(
        capsys,
        "--arena",
        write(tmp_path, data),
        "--tasks",
        "T1",
        "T2",
        "--genomes",
        500,
        "--json",
        out_json,
        "--source-tasks",  # none: only the trails decide the exit status
    )
    assert code == 1
    assert ("source", "source") not in lines
    line = lines[("T1", "feasibility")]
    assert " FAIL " in line
    assert "light 4 at (0.075, 0.675) cannot be reached at all" in line
    assert "walled in" in line
    assert "reached only 3 of 4 lights" in line  # the controller got as far as it could
    assert " PASS " in lines[("T1", "bootstrap")]
    assert " FAIL " in lines[("T1", "coverage")]
    # the other trail, which does not use that room, still passes everything
    assert all(
        " PASS " in lines[("T2", check)] for check in ("bootstrap", "feasibility", "coverage")
    )
    result = json.loads(out_json.read_text())
    assert result["tasks"]["T1"]["feasibility"]["unreachable_lights"] == [4]
    assert result["tasks"]["T2"]["passed"] is True


def test_a_light_in_a_closed_box_is_found_by_the_flood_fill_alone(rover):
    """Independent of any controller: a box of 4 walls around light 3 in an open room."""
    from fb_sim.arena import parse_arena

    walls = box(0.0, 0.0, 0.6, 0.4) + box(0.35, 0.1, 0.5, 0.25)
    data = {
        "name": "boxed",
        "walls": walls,
        "start": {"x": 0.1, "y": 0.2, "theta": 0.0},
        "episode": EPISODE,
        "tasks": {
            "source": {"kind": "source", "lights": [[0.2, 0.2]]},
            "X": {
                "kind": "target",
                "trail": [[0.2, 0.3], [0.55, 0.35], [0.425, 0.175], [0.1, 0.1]],
            },
        },
    }
    arena = parse_arena(data, "boxed", rover)
    space = FreeSpace(arena, rover.radius)
    route = trail_route(space, arena, "X")
    assert route.unreachable == (2,)
    assert route.nodes == ()
    # the inside of the box is free space of its own, not connected to the start
    inside = space.nodes_within((0.425, 0.175), rover.radius)
    assert inside.size > 0
    assert not np.isfinite(space.distances([space.start_node])[0][inside]).any()


@pytest.mark.parametrize(("gap", "passable"), [(0.050, False), (0.054, False), (0.07, True)])
def test_the_flood_fill_passes_a_doorway_only_if_the_body_fits(rover, gap, passable):
    """A wall across a room with a door of `gap`: the body (5.5 cm) fits through 7 cm, not
    through 5.4 cm; the light behind the wall is reachable exactly when it fits."""
    from fb_sim.arena import parse_arena

    y0 = 0.2 - gap / 2
    walls = [*box(0.0, 0.0, 0.4, 0.4), [0.2, 0.0, 0.2, y0], [0.2, y0 + gap, 0.2, 0.4]]
    data = {
        "name": "door",
        "walls": walls,
        "start": {"x": 0.1, "y": 0.2, "theta": 0.0},
        "episode": EPISODE,
        "tasks": {
            "T": {"kind": "target", "trail": [[0.1, 0.1], [0.1, 0.3], [0.3, 0.3], [0.3, 0.1]]}
        },
    }
    arena = parse_arena(data, "door", rover)
    route = trail_route(FreeSpace(arena, rover.radius), arena, "T")
    assert route.unreachable == (() if passable else (2, 3))
    if passable:  # start -> (0.1, 0.1) -> (0.1, 0.3) -> the door -> (0.3, 0.3) -> (0.3, 0.1)
        straight = 0.1 + 0.2 + 2 * math.hypot(0.1, 0.1) + 0.2
        assert straight - 8 * rover.radius <= route.length <= straight


def test_every_pose_of_the_hand_written_controller_is_in_the_start_s_free_space(
    shipped_arena, rover
):
    """Cross-check of the flood fill with the engine: where the rover really went (every pose,
    collision-free by the engine's rule) is next to free space connected to the start."""
    space = FreeSpace(shipped_arena, rover.radius)
    reachable = np.isfinite(space.distances([space.start_node])[0])
    for task in ("T1", "T4"):
        poses = hand_written(shipped_arena, task).results.trajectories[0]
        for x, y, _ in poses[::5]:
            near = space.nodes_within((x, y), 1.5 * space.step)
            assert reachable[near].any(), (task, x, y)


# --------------------------------------------------------------------------- (3) coverage


def test_a_room_without_source_lights_fails_the_coverage_check(tmp_path, rover):
    """Take the source lights out of fb-family-1's large room L (and its neighbours in the
    top-left room and the bottom corridor's west end): T2, which ends in L, is no longer
    covered."""
    data = family_1_data()
    removed = {(0.075, 0.375), (0.225, 0.225), (0.075, 0.675), (0.075, 0.075)}
    data["tasks"]["source"]["lights"] = [
        light for light in data["tasks"]["source"]["lights"] if tuple(light) not in removed
    ]
    arena = load_arena(write(tmp_path, data))
    report = check_family(arena, tasks=["T2", "T5"], genomes=50, source_tasks=())
    t2 = report.verdicts["T2"]["coverage"]
    assert not t2.passed
    assert "source task does not cover that corridor or room" in t2.reason
    assert t2.data["max_distance_m"] > 0.30
    assert report.verdicts["T5"]["coverage"].passed  # T5 never goes near L
    # the criterion itself: the same route is covered under a radius above its farthest point
    space = FreeSpace(arena, rover.radius)
    route = trail_route(space, arena, "T2")
    field = space.distance_to_points(arena.task("source").lights)
    farthest = t2.data["max_distance_m"]
    assert coverage_verdict(arena, "T2", route, space, field, farthest + 1e-3).passed
    assert not coverage_verdict(arena, "T2", route, space, field, farthest - 1e-3).passed


# --------------------------------------------------------------------------- threshold semantics


def test_the_bootstrap_threshold_allows_at_most_the_stated_fraction():
    # the default: none of the random genomes may reach 3 lights
    assert DEFAULT_THRESHOLD == 0.0
    assert bootstrap_passes(0, 10_000, DEFAULT_THRESHOLD)
    assert not bootstrap_passes(1, 10_000, DEFAULT_THRESHOLD)
    none = bootstrap_verdict(ReachFractions("T", 2000, (0.5, 0.25, 0, 0), 0.0, (1000, 500, 0, 0)))
    assert none.passed and "(allowed none)" in none.reason
    one = bootstrap_verdict(ReachFractions("T", 2000, (0.5, 0.25, 5e-4, 0), 0.0, (1000, 500, 1, 0)))
    assert not one.passed and "too often (1 of 2000, 0.050%; allowed none)" in one.reason
    # another threshold (the one before fb-family-2, 1 in 2,000): equality passes
    t = 1 / 2000
    assert bootstrap_passes(0, 2000, t)
    assert bootstrap_passes(1, 2000, t)  # exactly the threshold passes
    assert not bootstrap_passes(2, 2000, t)
    assert bootstrap_passes(5, 10_000, t)
    assert not bootstrap_passes(6, 10_000, t)
    assert not bootstrap_passes(1, 1000, t)  # one in a thousand is too often
    assert bootstrap_passes(0, 10, 0.0) and not bootstrap_passes(1, 10**6, 0.0)
    # the verdict counts genomes reaching >= 3 lights (those finishing included), not >= 2
    many_reach_two = ReachFractions("T", 2000, (0.5, 0.25, 0.0005, 0.0005), 0.0, (1000, 500, 1, 1))
    assert bootstrap_verdict(many_reach_two, t).passed
    two_reach_three = ReachFractions("T", 2000, (0.5, 0.25, 0.001, 0.0), 0.0, (1000, 500, 2, 0))
    verdict = bootstrap_verdict(two_reach_three, t)
    assert not verdict.passed
    assert "too often (2 of 2000, 0.100%; allowed <= 0.050%)" in verdict.reason


# --------------------------------------------------------------------------- (c) the family


def test_the_shipped_family_passes_every_check(tmp_path, capsys, shipped_arena):
    out_json = tmp_path / "family.json"
    code, lines, out = run(capsys, "--genomes", 2000, "--json", out_json)
    print(out)
    assert code == 0, out
    assert len(lines) == 6 * 3 + 1  # three checks per trail, the source check
    assert all(" PASS " in line for line in lines.values())
    assert out.splitlines()[-1].startswith(
        "PASS: all 6 trails pass all 3 checks, the source task passes the source check"
    )
    result = json.loads(out_json.read_text())
    assert result["passed"] is True
    assert result["arena"] == "fb-family-2"
    assert result["arena_sha256"] == shipped_arena.sha256
    assert len(result["arena_sha256"]) == 64
    assert result["settings"]["genomes"] == 2000
    assert result["settings"]["engine"] == "fast"  # the one engine, as the published files say
    for task in ("T1", "T2", "T3", "T4", "T5", "T6"):
        checks = result["tasks"][task]
        assert checks["bootstrap"]["at_least_counts"][2] == 0  # none of 2,000
        assert checks["feasibility"]["controller_lights"] == 4
        assert checks["feasibility"]["route_length_m"] < checks["feasibility"]["episode_reach_m"]
        assert checks["coverage"]["max_distance_m"] <= checks["coverage"]["radius_m"]
    source = result["sources"]["source"]
    assert source["passed"] is True
    assert source["route_share"] <= source["max_route_share"] == 0.6
    assert source["controller_lights"] >= source["min_controller_lights"] == 11
    assert result["settings"]["source_tasks"] == ["source"]


# --------------------------------------------------------------------------- the command line


def test_help_lists_the_options(capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(["--help"])
    assert exit_info.value.code == 0
    out = capsys.readouterr().out
    for option in (
        "--genomes",
        "--seed",
        "--arena",
        "--tasks",
        "--json",
        "--threshold",
        "--source-tasks",
        "--source-route-share",
        "--source-min-lights",
    ):
        assert option in out


def test_bad_usage_exits_2(tmp_path, capsys):
    assert main(["--tasks", "T9", "--genomes", "10"]) == 2
    assert "unknown task 'T9'" in capsys.readouterr().err
    assert main(["--tasks", "source", "--genomes", "10"]) == 2
    assert "source task" in capsys.readouterr().err
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: x\n")
    assert main(["--arena", str(bad)]) == 2
    assert str(bad) in capsys.readouterr().err
    with pytest.raises(SystemExit) as exit_info:
        main(["--genomes", "0"])
    assert exit_info.value.code == 2
    with pytest.raises(SystemExit) as exit_info:
        main(["--grid", "wide"])
    assert exit_info.value.code == 2
    err = capsys.readouterr().err
    assert err == (
        "acceptance: error: --genomes: expected a positive integer, got '0' (see `acceptance "
        "--help`)\nacceptance: error: --grid: expected a positive length in m, got 'wide' (see "
        "`acceptance --help`)\n"
    )
    with pytest.raises(SystemExit) as exit_info:  # there is one engine: nothing to choose
        main(["--engine", "numpy"])
    assert exit_info.value.code == 2
    assert "unrecognized arguments: --engine numpy" in capsys.readouterr().err


def test_random_genomes_depend_on_seed_and_task_only(shipped_arena):
    a = task_rng(1, "T1").random(3)
    assert np.array_equal(a, task_rng(1, "T1").random(3))
    assert not np.array_equal(a, task_rng(1, "T2").random(3))
    assert not np.array_equal(a, task_rng(2, "T1").random(3))
    assert DEFAULT_THRESHOLD * 10_000 == 0
