"""The task-family generator (fb_sim.families): generated trails meet every constraint (checked
here independently of the generator's own checks) and pass the acceptance test, generation is
deterministic per seed, the file is an arena file, the source layout covers free space, the
structural checks name each violation, and the command line round-trips."""

import dataclasses
import hashlib
import itertools
import math
import os
import re
import subprocess
import sys
from collections import Counter

import numpy as np
import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

import fb_common.files
from fb_common.config import ConfigError
from fb_sim import families_cli
from fb_sim.acceptance import check_family
from fb_sim.acceptance_cli import main as acceptance_main
from fb_sim.arena import Task, default_arena_path, load_arena, parse_arena
from fb_sim.families import (
    GenerationError,
    GeneratorSettings,
    TrailSampler,
    generate_family,
    generate_source_layout,
    light_candidates,
    load_generator_settings,
    parse_generator_settings,
    trail_violations,
)
from fb_sim.families_cli import main
from fb_sim.family_file import family_document, write_family
from fb_sim.geometry import point_segment_distances, segments_cross
from fb_sim.routes import FreeSpace, episode_reach, trail_route

GENOMES = 300
"""Random genomes per trail in these tests (the default is 10,000)."""


@pytest.fixture(scope="module")
def small():
    """The shipped settings with few genomes (threshold 1/5000 of 300: no genome may reach 3)."""
    return load_generator_settings(overrides={"genomes": GENOMES})


@pytest.fixture(scope="module")
def space(shipped_arena, rover):
    return FreeSpace(shipped_arena, rover.radius, GeneratorSettings().grid_step)


@pytest.fixture(scope="module")
def family_1(rover):
    """fb-family-1, the first shipped maze: the tests of its cells and trails use it."""
    return load_arena(default_arena_path().with_name("fb-family-1.yaml"), rover)


@pytest.fixture(scope="module")
def space_1(family_1, rover):
    return FreeSpace(family_1, rover.radius, GeneratorSettings().grid_step)


@pytest.fixture(scope="module")
def family_seed5(shipped_arena, rover, small):
    return generate_family(shipped_arena, 3, 5, small, rover=rover)


def with_trail(arena, name, lights, source):
    """The arena holding only the source task `source` (L, 2) and the target trail `name`."""
    tasks = {
        "source": Task("source", "source", np.asarray(source, dtype=float)),
        name: Task(name, "target", np.asarray(lights, dtype=float)),
    }
    return dataclasses.replace(arena, tasks=tasks)


def assert_structure(arena, space, lights, s, rover):
    """Every structural constraint, checked here without fb_sim.families."""
    walls = arena.walls
    lights = np.asarray(lights)
    assert lights.shape == (4, 2)
    # on the lattice offset + k * spacing
    k = (lights - s.light_offset) / s.light_spacing
    assert np.allclose(k, np.round(k), atol=1e-9)
    # 4 distinct lights
    assert len({tuple(p) for p in lights.tolist()}) == 4
    # each clear of walls
    assert point_segment_distances(lights, walls).min() >= s.min_wall_clearance
    # consecutive lights out of each other's sight: some wall crosses each segment
    for a, b in itertools.pairwise(lights):
        assert segments_cross(a, b, walls).any(), (a, b)
    # light 1 hidden from the start
    assert segments_cross(np.array(arena.start[:2]), lights[0], walls).any()
    # every light reachable, route length within bounds
    route = trail_route(space, with_trail(arena, "X", lights, lights[:1]), "X")
    assert route.unreachable == ()
    assert s.min_route_m <= route.length <= s.max_route_share * episode_reach(arena, rover)
    return route


# --------------------------------------------------------------------------- properties


@settings(max_examples=5, deadline=None)
@given(seed=st.integers(min_value=0, max_value=2**31 - 1))
def test_generated_trails_meet_every_constraint_and_pass_acceptance(
    seed, shipped_arena, rover, space, small, tmp_path_factory
):
    family = generate_family(shipped_arena, 2, seed, small, rover=rover)
    assert [t.name for t in family.trails] == ["G01", "G02"]
    assert family.attempts == sum(family.rejections.values()) + len(family.trails)
    assert [t.attempt for t in family.trails] == sorted({t.attempt for t in family.trails})
    assert family.trails[-1].attempt == family.attempts
    source = shipped_arena.task("source").lights
    assert np.array_equal(family.source_lights, source)
    for trail in family.trails:
        route = assert_structure(shipped_arena, space, trail.lights, small, rover)
        assert trail.route_length == pytest.approx(route.length)
        assert all(trail.acceptance[c]["passed"] for c in ("bootstrap", "feasibility", "coverage"))
        # coverage, independently: every route point near a source light along free space
        along = space.distance_to_points(source)[list(route.nodes)]
        assert along.max() <= small.coverage_radius
    assert len({tuple(t.lights.ravel()) for t in family.trails}) == len(family.trails)
    # the whole acceptance command's checks on the written file, with the same genomes
    path = write_family(tmp_path_factory.mktemp("prop") / "family.yaml", family)
    report = check_family(
        load_arena(path), genomes=GENOMES, seed=seed, threshold=small.threshold, rover=rover
    )
    assert report.passed, report.lines()
    for trail in family.trails:
        counts = report.verdicts[trail.name]["bootstrap"].data["at_least_counts"]
        assert counts == trail.acceptance["bootstrap"]["at_least_counts"]


def test_the_sampler_draws_every_sight_constrained_trail_equally_often(shipped_arena, space):
    s = GeneratorSettings()
    candidates = light_candidates(shipped_arena, space, s)
    sampler = TrailSampler(shipped_arena, candidates, s)
    rng = np.random.default_rng(0)
    draws = [sampler.draw(rng) for _ in range(4000)]
    walls = shipped_arena.walls
    start = np.array(shipped_arena.start[:2])
    for picks in draws[:400]:
        lights = candidates[list(picks)]
        assert segments_cross(start, lights[0], walls).any()
        assert all(segments_cross(a, b, walls).any() for a, b in itertools.pairwise(lights))
    # exact enumeration: the share of sequences starting at each candidate
    k = len(candidates)
    hidden = np.array(
        [
            [i != j and segments_cross(candidates[i], candidates[j], walls).any() for j in range(k)]
            for i in range(k)
        ]
    )
    first = np.array([segments_cross(start, c, walls).any() for c in candidates])
    ways = first * (hidden.astype(int) @ hidden.astype(int) @ hidden.astype(int) @ np.ones(k))
    expected = ways / ways.sum() * len(draws)
    counts = Counter(p[0] for p in draws)
    for i in range(k):
        assert abs(counts.get(i, 0) - expected[i]) <= 5 * math.sqrt(expected[i] + 1), i


# --------------------------------------------------------------------------- determinism, file


def test_generation_is_deterministic_per_seed(shipped_arena, rover, small, family_seed5, tmp_path):
    again = generate_family(shipped_arena, 3, 5, small, rover=rover)
    assert [t.lights.tolist() for t in again.trails] == [
        t.lights.tolist() for t in family_seed5.trails
    ]
    assert again.attempts == family_seed5.attempts
    assert again.rejections == family_seed5.rejections
    a = write_family(tmp_path / "a.yaml", family_seed5).read_bytes()
    b = write_family(tmp_path / "b.yaml", again).read_bytes()
    assert a == b
    # fewer trails under the same seed: the same first trails (same names, same genomes)
    fewer = generate_family(shipped_arena, 2, 5, small, rover=rover)
    assert [t.lights.tolist() for t in fewer.trails] == [
        t.lights.tolist() for t in family_seed5.trails[:2]
    ]
    other = generate_family(shipped_arena, 2, 6, small, rover=rover)
    assert [t.lights.tolist() for t in other.trails] != [t.lights.tolist() for t in fewer.trails]
    assert write_family(tmp_path / "c.yaml", other).read_bytes() != a


def test_the_written_file_is_an_arena_file_holding_the_family(
    shipped_arena, rover, small, family_seed5, tmp_path
):
    path = write_family(tmp_path / "family.yaml", family_seed5)
    assert not [p for p in tmp_path.iterdir() if p.name != "family.yaml"]  # no temporary left
    loaded = load_arena(path, rover)
    assert loaded.name == f"{shipped_arena.name}-generated-seed5"
    assert loaded.task_names == ("source", "G01", "G02", "G03")
    assert np.array_equal(loaded.walls, shipped_arena.walls)
    assert loaded.start == shipped_arena.start
    assert (loaded.step_duration, loaded.max_steps) == (5.0, 200)
    assert np.array_equal(loaded.task("source").lights, shipped_arena.task("source").lights)
    for trail in family_seed5.trails:
        task = loaded.task(trail.name)
        assert task.kind == "target"
        assert np.array_equal(task.lights, trail.lights)  # lattice points exact
        assert f"{trail.route_length:.2f} m" in task.description
    gen = loaded.generator
    assert gen["seed"] == 5
    assert gen["base_arena"]["sha256"] == shipped_arena.sha256
    assert gen["base_arena"]["file"] == "arena.yaml"
    assert parse_generator_settings(gen["settings"], str(path)) == small
    assert gen["attempts"] == family_seed5.attempts
    assert gen["rejections"] == family_seed5.rejections
    assert set(gen["trails"]) == {"G01", "G02", "G03"}
    g1 = gen["trails"]["G01"]
    assert g1["attempt"] == family_seed5.trails[0].attempt
    assert g1["acceptance"]["bootstrap"]["genomes"] == GENOMES
    assert g1["acceptance"]["feasibility"]["controller_finished"] is True
    text = path.read_text()
    assert "seconds" not in text  # no timing in the file: byte-identical per seed
    assert yaml.safe_load(text) == family_document(family_seed5)
    assert loaded.sha256 == hashlib.sha256(path.read_bytes()).hexdigest()


def test_parse_arena_accepts_a_generator_mapping_and_nothing_else(shipped_arena, rover):
    data = yaml.safe_load(open(shipped_arena.source_file).read())
    assert parse_arena(data, "x.yaml", rover).generator is None
    data["generator"] = {"seed": 3, "anything": [1, 2]}
    assert parse_arena(data, "x.yaml", rover).generator == {"seed": 3, "anything": [1, 2]}
    data["generator"] = [1, 2]
    with pytest.raises(ConfigError, match=r"x\.yaml: field 'generator': must be a mapping"):
        parse_arena(data, "x.yaml", rover)


def test_gives_up_after_max_attempts_with_the_counts(shipped_arena, rover, small):
    with pytest.raises(GenerationError, match=r"gave up after 3 attempts.*found 0 of 2 trails"):
        generate_family(
            shipped_arena, 2, 1, dataclasses.replace(small, max_attempts=3), rover=rover
        )
    try:
        generate_family(
            shipped_arena, 2, 1, dataclasses.replace(small, max_attempts=3), rover=rover
        )
    except GenerationError as error:
        assert error.found == 0 and error.attempts == 3
        assert sum(error.rejections.values()) == 3
        assert all(f"{k} {v}" in str(error) for k, v in error.rejections.items())


# --------------------------------------------------------------------------- candidates, layout


def test_light_candidates_are_the_reachable_cell_centres(family_1, space_1):
    """On fb-family-1 (8 x 6 cells)."""
    s = GeneratorSettings()
    candidates = light_candidates(family_1, space_1, s)
    assert candidates.shape == (31, 2)  # 48 cells, 17 of them solid
    cells = {(round((x - 0.075) / 0.15), round((y - 0.075) / 0.15)) for x, y in candidates}
    assert (3, 1) not in cells and (2, 4) not in cells  # solid blocks
    assert point_segment_distances(candidates, family_1.walls).min() >= s.min_wall_clearance
    every_light = np.concatenate([t.lights for t in family_1.tasks.values()])
    assert {tuple(p) for p in every_light.tolist()} <= {tuple(p) for p in candidates.tolist()}
    # no cell centre is 10 cm from every wall
    wide = light_candidates(family_1, space_1, dataclasses.replace(s, min_wall_clearance=0.1))
    assert wide.tolist() == []


def test_light_candidates_of_the_shipped_maze_are_its_free_cells(shipped_arena, space):
    """Every cell centre of the shipped maze that is not solid is a candidate, and every light
    of its tasks is one."""
    s = GeneratorSettings()
    candidates = light_candidates(shipped_arena, space, s)
    xmin, ymin, xmax, ymax = shipped_arena.bounds
    columns, rows = round((xmax - xmin) / 0.15), round((ymax - ymin) / 0.15)
    centres = np.array(
        [[0.075 + 0.15 * c, 0.075 + 0.15 * r] for r in range(rows) for c in range(columns)]
    )
    free = np.isfinite(space.distances([space.start_node])[0])
    open_cells = [p for p in centres if free[space.nodes_within(p, space.radius)].any()]
    assert len(candidates) == len(open_cells) < len(centres)
    every_light = np.concatenate([t.lights for t in shipped_arena.tasks.values()])
    assert {tuple(p) for p in every_light.tolist()} <= {tuple(p) for p in candidates.tolist()}


@pytest.mark.parametrize("seed", [1, 2])
def test_the_source_layout_covers_every_reachable_free_node(shipped_arena, rover, space, seed):
    s = GeneratorSettings()
    layout = generate_source_layout(shipped_arena, seed, s, rover)
    assert np.array_equal(layout, generate_source_layout(shipped_arena, seed, s, rover))
    reachable = np.isfinite(space.distances([space.start_node])[0])
    along = space.distance_to_points(layout)
    assert along[reachable].max() <= s.coverage_radius
    candidates = {tuple(p) for p in light_candidates(shipped_arena, space, s).tolist()}
    assert {tuple(p) for p in layout.tolist()} <= candidates
    assert len({tuple(p) for p in layout.tolist()}) == len(layout) < len(candidates)
    # a given count: exactly that many, the greedy order's first ones
    assert np.array_equal(
        generate_source_layout(shipped_arena, seed, s, rover, lights=3), layout[:3]
    )
    more = generate_source_layout(shipped_arena, seed, s, rover, lights=len(layout) + 2)
    assert len(more) == len(layout) + 2 and np.array_equal(more[: len(layout)], layout)
    with pytest.raises(ValueError, match="lights must be in"):
        generate_source_layout(shipped_arena, seed, s, rover, lights=99)


def test_source_layouts_differ_between_some_seeds(shipped_arena, rover):
    s = GeneratorSettings()
    layouts = {generate_source_layout(shipped_arena, k, s, rover).tobytes() for k in range(3)}
    assert len(layouts) > 1


# --------------------------------------------------------------------------- violations


def test_a_shipped_trail_meets_the_constraints(family_1, rover, space_1):
    """fb-family-1's T1 meets them; its T4 only breaks the start's line of sight."""
    s = GeneratorSettings()
    assert trail_violations(family_1, space_1, family_1.task("T1").lights, s, rover) == []
    # T4's first light is in sight of the start down the bottom corridor
    t4 = family_1.task("T4").lights
    assert [v for v in trail_violations(family_1, space_1, t4, s, rover)] == [
        "light 1 at (0.525, 0.075) is in line of sight of the start (1.125, 0.075)"
    ]
    no_start_rule = dataclasses.replace(s, hidden_from_start=False)
    assert trail_violations(family_1, space_1, t4, no_start_rule, rover) == []


def test_each_kind_of_violation_is_named(family_1, rover, space_1):
    """On fb-family-1's trails and cells."""
    s = GeneratorSettings()
    t1 = family_1.task("T1").lights.copy()

    def violations(lights, **changes):
        return trail_violations(
            family_1, space_1, np.asarray(lights), dataclasses.replace(s, **changes), rover
        )

    # T2's last two lights are each in sight of the one before (middle corridor, large room)
    t2 = violations(family_1.task("T2").lights)
    assert len(t2) == 2
    assert t2[0].startswith("light 3 at (0.225, 0.525) is in line of sight of light 2 at (0.675")
    assert t2[1].startswith("light 4 at (0.075, 0.225) is in line of sight of light 3 at (0.225")
    # two consecutive lights in the same corridor, in sight (light 2 up P from light 1)
    in_sight = t1.copy()
    in_sight[1] = [0.825, 0.375]
    found = violations(in_sight)
    assert any("light 2 at (0.825, 0.375) is in line of sight of light 1" in v for v in found)
    # a light next to a wall (3.5 cm from the side corridor's west wall)
    near = t1.copy()
    near[0] = [0.785, 0.225]
    found = violations(near)
    assert any(re.search(r"light 1 at \(0.785, 0.225\) is 0.035 m from wall \d+", v) for v in found)
    # the same light twice
    twice = t1.copy()
    twice[2] = twice[0]
    assert any("lights 1 and 3 are the same point" in v for v in violations(twice))
    # a light inside the solid block: clear of walls, out of sight, but walled in
    walled = t1.copy()
    walled[1] = [0.525, 0.3]
    found = violations(walled)
    assert any("light 2 at (0.525, 0.300) cannot be reached" in v for v in found)
    assert not any("route" in v for v in found)
    # route bounds: T1's route is 1.65 m
    short = violations(t1, min_route_m=2.0)
    assert len(short) == 1 and "shorter than the minimum 2 m" in short[0]
    long = violations(t1, max_route_share=0.3)
    assert len(long) == 1 and "longer than 0.3 x 5.00 m = 1.50 m" in long[0]
    with pytest.raises(ValueError, match=r"\(4, 2\)"):
        violations(t1[:3])


# --------------------------------------------------------------------------- settings


def test_the_shipped_settings_file_holds_the_defaults():
    assert load_generator_settings() == GeneratorSettings()
    assert GeneratorSettings().threshold == 1 / 5000


def test_bad_settings_name_the_file_and_the_field(tmp_path):
    bad = tmp_path / "s.yaml"
    bad.write_text("genomes: 0\n")
    with pytest.raises(ConfigError, match=r"s\.yaml: field 'genomes': must be in \[1, inf\]"):
        load_generator_settings(bad)
    bad.write_text("spacing: 0.1\n")
    with pytest.raises(ConfigError, match=r"s\.yaml: top level: unknown key\(s\) spacing"):
        load_generator_settings(bad)
    bad.write_text("hidden_from_start: 1\n")
    with pytest.raises(ConfigError, match="field 'hidden_from_start': must be true or false"):
        load_generator_settings(bad)
    partial = tmp_path / "p.yaml"
    partial.write_text("min_route_m: 1.0\n")
    got = load_generator_settings(partial, {"genomes": 500})
    assert got == dataclasses.replace(GeneratorSettings(), min_route_m=1.0, genomes=500)
    with pytest.raises(ConfigError, match=r"--set: field 'threshold': must be in \[0, 1\]"):
        load_generator_settings(overrides={"threshold": 2})


# --------------------------------------------------------------------------- command line


def test_generate_then_check_round_trip(tmp_path, capsys):
    out = tmp_path / "fam.yaml"
    args = [
        "generate",
        "--trails",
        "2",
        "--seed",
        "4",
        "--output",
        str(out),
        "--set",
        f"genomes={GENOMES}",
    ]
    assert main(args) == 0
    captured = capsys.readouterr()
    progress = [line for line in captured.err.splitlines() if "accepted at attempt" in line]
    assert [line.split()[1] for line in progress] == ["G01:", "G02:"]
    assert f"wrote {out}: 2 trails" in captured.out
    assert load_arena(out).generator["seed"] == 4
    assert main(["check", str(out)]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert [line.split()[:2] for line in lines[1:3]] == [["G01", "PASS"], ["G02", "PASS"]]
    assert lines[-1] == "PASS: all 2 trails"
    # the acceptance command reads the same file
    assert acceptance_main(["--arena", str(out), "--genomes", str(GENOMES)]) == 0
    capsys.readouterr()
    # refuses to overwrite; --force does
    before = out.read_bytes()
    assert main(args) == 2
    assert "families: error:" in capsys.readouterr().err and out.read_bytes() == before
    assert main([*args, "--force", "--quiet"]) == 0
    captured = capsys.readouterr()
    assert "accepted at attempt" not in captured.err
    assert out.read_bytes() == before  # same seed, same bytes
    # a tampered trail fails the check: light 2 moved onto light 1
    data = yaml.safe_load(out.read_text())
    data["tasks"]["G01"]["trail"][1] = data["tasks"]["G01"]["trail"][0]
    tampered = tmp_path / "tampered.yaml"
    tampered.write_text(yaml.safe_dump(data))
    assert main(["check", str(tampered)]) == 1
    lines = capsys.readouterr().out.splitlines()
    assert lines[1].split()[:2] == ["G01", "FAIL"] and "structure:" in lines[1]
    assert lines[2].split()[:2] == ["G02", "PASS"]
    assert lines[-1].startswith("FAIL: 1 of 2 trails fail: G01")


def test_generated_source_layout_from_the_command_line(tmp_path, capsys):
    out = tmp_path / "fam.yaml"
    code = main(
        [
            "generate",
            "--trails",
            "1",
            "--seed",
            "2",
            "--output",
            str(out),
            "--quiet",
            "--set",
            f"genomes={GENOMES}",
            "--source-lights",
            "11",
        ]
    )
    assert code == 0, capsys.readouterr().err
    family = load_arena(out)
    assert family.task("source").light_count == 11
    assert family.generator["source_layout"] == "generated"
    assert main(["check", str(out)]) == 0


def test_bad_input_exits_2_with_the_message(tmp_path, capsys, shipped_arena):
    out = str(tmp_path / "x.yaml")
    cases = [
        (
            ["generate", "--trails", "2", "--output", out, "--arena", str(tmp_path / "none.yaml")],
            "none.yaml",
        ),
        (["generate", "--trails", "2", "--output", out, "--set", "genomes=-1"], "'genomes'"),
        (["generate", "--trails", "2", "--output", out, "--set", "colour=red"], "colour"),
        (["generate", "--trails", "2", "--output", out, "--set", "genomes"], "key=value"),
        (
            [
                "generate",
                "--trails",
                "2",
                "--output",
                out,
                "--source-layout",
                "arena",
                "--source-lights",
                "3",
            ],
            "--source-layout generated",
        ),
        (
            ["generate", "--trails", "2", "--output", str(tmp_path / "no" / "x.yaml")],
            "does not exist",
        ),
        (["check", shipped_arena.source_file], "not a generated family file"),
        (["check", str(tmp_path / "none.yaml")], "cannot read the file"),
        # argparse's errors: one line too, not the usage text first
        (
            ["generate", "--trails", "-1", "--output", out],
            "--trails: expected a positive integer, got '-1' (see `families generate --help`)",
        ),
        (
            ["generate", "--trails", "x", "--output", out],
            "families: error: --trails: expected a positive integer, got 'x' "
            "(see `families generate --help`)",
        ),
        (["generate", "--trails", "0", "--output", out], "expected a positive integer, got '0'"),
        (
            ["generate", "--trails", "2", "--seed", "-3", "--output", out],
            "--seed: expected a seed (an integer >= 0), got '-3'",
        ),
        (["generate", "--trails", "2"], "the following arguments are required: --output"),
        (
            ["check", str(tmp_path / "none.yaml"), "--genomes", "0"],
            "--genomes: expected a positive integer, got '0'",
        ),
        (["frob"], "invalid choice: 'frob'"),
        (
            ["generate", "--trails", "2", "--output", out, "--set", "genomes=[1"],
            "--set genomes: '[1' is not a valid YAML value (expected ',' or ']'",
        ),
    ]
    not_yaml = tmp_path / "settings.yaml"
    not_yaml.write_text("genomes: 10\nthreshold: 0.5: 1\n")
    cases.append(
        (
            ["generate", "--trails", "2", "--output", out, "--settings", str(not_yaml)],
            f"{not_yaml}: line 2, column 15: not valid YAML: mapping values are not allowed here",
        )
    )
    not_family = tmp_path / "notes.yaml"
    not_family.write_text("- just\n- a list\n")
    cases.append((["check", str(not_family)], f"{not_family}: top level: must be a mapping"))
    for argv, message in cases:
        assert main(argv) == 2, argv
        err = capsys.readouterr().err
        assert err.startswith("families: error: ") and message in err, (argv, err)
        assert len(err.splitlines()) == 1 and err.endswith("\n"), (argv, err)
    assert not os.path.exists(out)
    assert main(["--help"]) == 0
    assert "examples:" in capsys.readouterr().out


def test_fb_debug_shows_the_traceback_of_a_bad_input(tmp_path):
    """Without FB_DEBUG a bad input is one line and exit 2; FB_DEBUG=1 shows the traceback."""
    argv = [sys.executable, "-m", "fb_sim.families_cli", "check", str(tmp_path / "none.yaml")]
    plain = subprocess.run(
        argv, capture_output=True, text=True, env={**os.environ, "FB_DEBUG": "0"}, check=False
    )
    assert plain.returncode == 2
    assert plain.stderr.startswith("families: error: ") and len(plain.stderr.splitlines()) == 1
    debug = subprocess.run(
        argv, capture_output=True, text=True, env={**os.environ, "FB_DEBUG": "1"}, check=False
    )
    assert debug.returncode != 0
    assert "Traceback (most recent call last)" in debug.stderr
    assert "ConfigError" in debug.stderr and "cannot read the file" in debug.stderr


def test_exhausted_attempts_exit_1(tmp_path, capsys):
    out = tmp_path / "x.yaml"
    assert main(["generate", "--trails", "2", "--output", str(out), "--set", "max_attempts=2"]) == 1
    err = capsys.readouterr().err
    assert err.startswith("families: error: gave up after 2 attempts")
    assert len(err.splitlines()) == 1
    assert not out.exists()


def test_ctrl_c_exits_130_and_writes_nothing(tmp_path, capsys, monkeypatch):
    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(families_cli, "generate_family", interrupted)
    out = tmp_path / "x.yaml"
    assert main(["generate", "--trails", "2", "--output", str(out)]) == 130
    assert "interrupted" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


def test_a_failed_write_leaves_no_file(tmp_path, family_seed5, monkeypatch):
    def broken(*args):
        raise KeyboardInterrupt

    monkeypatch.setattr(fb_common.files.os, "replace", broken)
    with pytest.raises(KeyboardInterrupt):
        write_family(tmp_path / "f.yaml", family_seed5)
    assert list(tmp_path.iterdir()) == []
