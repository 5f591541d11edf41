"""The arena file: the shipped one, and each kind of bad file refused with file and field."""

import copy
import math

import numpy as np
import pytest
import yaml
from sim_fixtures import arena_data

from fb_controller.config import ConfigError
from fb_sim.arena import TRAIL_LENGTH, UnknownTaskError, load_arena
from fb_sim.geometry import point_segment_distances


def test_shipped_arena_has_the_papers_tasks(shipped_arena):
    arena = shipped_arena
    assert arena.task_names == ("source", "T1", "T2", "T3", "T4", "T5", "T6")
    assert arena.task("source").is_source and arena.task("source").light_count == 13
    for name in arena.target_task_names:
        assert arena.task(name).light_count == TRAIL_LENGTH
    assert (arena.step_duration, arena.max_steps, arena.light_reward) == (5.0, 200, 50.0)
    xmin, ymin, xmax, ymax = arena.bounds
    x, y, theta = arena.start
    assert x > (xmin + xmax) / 2 and y < (ymin + ymax) / 2  # bottom right ...
    assert math.cos(theta) == pytest.approx(-1.0)  # ... facing left
    assert len(arena.sha256) == 64


def test_unknown_task_lists_the_known_ones(shipped_arena):
    with pytest.raises(UnknownTaskError) as error:
        shipped_arena.task("T7")
    assert "T7" in str(error.value) and "T1" in str(error.value) and "source" in str(error.value)
    assert isinstance(error.value, KeyError) and isinstance(error.value, ValueError)


def test_corridors_are_wide_enough(shipped_arena):
    """Every light keeps at least the corridor half-width minus a margin from the walls."""
    for name in shipped_arena.task_names:
        gaps = point_segment_distances(shipped_arena.task(name).lights, shipped_arena.walls)
        assert gaps.min() > 0.0275


def write(tmp_path, data, name="arena.yaml"):
    path = tmp_path / name
    path.write_text(yaml.safe_dump(data))
    return path


def edited(edit):
    data = arena_data(
        tasks={
            "source": {"kind": "source", "lights": [[1.5, 1.5]]},
            "T3": {"kind": "target", "trail": [[0.5, 0.5], [0.6, 0.6], [0.7, 0.7], [0.8, 0.8]]},
        }
    )
    data = copy.deepcopy(data)
    edit(data)
    return data


def set_path(path, value):
    def edit(data):
        node = data
        for key in path[:-1]:
            node = node[key]
        node[path[-1]] = value

    return edit


CASES = [
    ("missing field", lambda d: d.pop("start"), "top level", "start"),
    ("extra field", set_path(["colour"], "red"), "top level", "colour"),
    ("extra task field", set_path(["tasks", "T3", "colour"], 1), "tasks.T3", "colour"),
    ("wrong type", set_path(["episode", "max_steps"], "many"), "episode.max_steps", "integer"),
    ("bool is no number", set_path(["start", "x"], True), "start.x", "number"),
    ("bad kind", set_path(["tasks", "T3", "kind"], "other"), "tasks.T3.kind", "source, target"),
    ("zero-length wall", set_path(["walls", 2], [1.0, 1.0, 1.0, 1.0]), "walls[2]", "non-zero"),
    ("short wall row", set_path(["walls", 1], [1.0, 1.0, 1.0]), "walls[1]", "exactly 4"),
    (
        "nan in a wall",
        set_path(["walls", 0], [0.0, 0.0, float("nan"), 0.0]),
        "walls[0][2]",
        "finite",
    ),
    (
        "light in a wall",
        set_path(["tasks", "T3", "trail", 2], [1.99, 1.0]),
        "tasks.T3.trail[2]",
        "body radius",
    ),
    (
        "light outside",
        set_path(["tasks", "source", "lights", 0], [2.5, 1.0]),
        "tasks.source.lights[0]",
        "inside the arena",
    ),
    ("start touching a wall", set_path(["start", "x"], 0.0275), "start", "body radius"),
    (
        "short trail",
        set_path(["tasks", "T3", "trail"], [[0.5, 0.5]] * 3),
        "tasks.T3.trail",
        "exactly 4",
    ),
    (
        "long trail",
        set_path(["tasks", "T3", "trail"], [[0.5, 0.5]] * 5),
        "tasks.T3.trail",
        "exactly 4",
    ),
    (
        "trail under lights",
        set_path(["tasks", "T3", "lights"], [[0.5, 0.5]]),
        "tasks.T3.lights",
        "trail",
    ),
    ("no lights", set_path(["tasks", "source", "lights"], []), "tasks.source.lights", "at least 1"),
    (
        "negative step",
        set_path(["episode", "step_duration"], -5),
        "episode.step_duration",
        "(0, inf]",
    ),
    ("no tasks", set_path(["tasks"], {}), "tasks", "at least one"),
]


@pytest.mark.parametrize(
    ("edit", "field", "words"), [c[1:] for c in CASES], ids=[c[0] for c in CASES]
)
def test_bad_arena_files_are_refused_naming_file_and_field(tmp_path, edit, field, words):
    path = write(tmp_path, edited(edit), "bad_arena.yaml")
    with pytest.raises(ConfigError) as error:
        load_arena(path)
    message = str(error.value)
    assert "bad_arena.yaml" in message
    assert error.value.field == field or field == "top level"
    assert (f"field '{field}'" in message) if field != "top level" else ("top level" in message)
    assert words in message


def test_a_good_fixture_file_loads(tmp_path):
    arena = load_arena(write(tmp_path, edited(lambda d: None)))
    assert arena.task("T3").initial_lights_on().tolist() == [True, False, False, False]
    assert np.array_equal(arena.task("source").initial_lights_on(), [True])


def test_not_yaml_or_missing(tmp_path):
    path = tmp_path / "broken.yaml"
    path.write_text("walls: [[0, 0\n")
    with pytest.raises(ConfigError, match=r"broken\.yaml"):
        load_arena(path)
    with pytest.raises(ConfigError, match="cannot read"):
        load_arena(tmp_path / "nothing.yaml")
