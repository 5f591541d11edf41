"""The arena file: the shipped one, and each kind of bad file refused with file and field."""

import copy
import math

import numpy as np
import pytest
import yaml
from sim_fixtures import arena_data

from fb_common.config import ConfigError
from fb_sim.arena import TRAIL_LENGTH, UnknownTaskError, default_arena_path, load_arena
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


ROOMS = {
    # family: room -> its cells (column, row) on the 15 cm grid drawn in the file's header
    "fb-family-1": {
        "A": [(0, 4), (0, 5)],
        "L": [(0, 1), (0, 2), (0, 3), (1, 1), (1, 2), (1, 3)],
        "B": [(7, 4), (7, 5)],
    },
    "fb-family-2": {
        "A": [(0, 3), (0, 4)],
        "L": [(0, 1), (0, 2), (1, 1), (1, 2)],
        "B": [(5, 3), (5, 4)],
    },
}
FAMILY_FILES = {"fb-family-1": "fb-family-1.yaml", "fb-family-2": "arena.yaml"}


def cell_of(point):
    return (round((point[0] - 0.075) / 0.15), round((point[1] - 0.075) / 0.15))


@pytest.fixture(scope="module", params=sorted(FAMILY_FILES))
def family(request):
    """Each shipped family: the default arena.yaml (fb-family-2) and fb-family-1.yaml."""
    arena = load_arena(default_arena_path().with_name(FAMILY_FILES[request.param]))
    assert arena.name == request.param
    return arena


def test_the_default_arena_is_fb_family_2(shipped_arena):
    assert shipped_arena.name == "fb-family-2"
    assert shipped_arena.source_file == str(default_arena_path())


def test_trails_end_where_the_paper_says(family):
    """T1 ends in the top-left narrow room A, T2 in the large room L below it, T5 inside the
    right-top narrow room B (the cells of each room by the grid drawn in the file's header);
    A is above L, at the left wall, and B at the right wall, both in the top rows."""
    rooms = ROOMS[family.name]
    ends = {"T1": "A", "T2": "L", "T5": "B"}
    for task, room in ends.items():
        assert cell_of(family.task(task).lights[-1]) in rooms[room], task
    xmin, ymin, xmax, ymax = family.bounds
    top = round((ymax - ymin) / 0.15) - 1
    columns = round((xmax - xmin) / 0.15)
    assert {c for c, _ in rooms["A"]} == {0} and max(r for _, r in rooms["A"]) == top
    assert min(r for _, r in rooms["A"]) == max(r for _, r in rooms["L"]) + 1
    assert {c for c, _ in rooms["B"]} == {columns - 1} and max(r for _, r in rooms["B"]) == top
    # the start: bottom-right corner cell, facing left (west)
    assert cell_of(family.start[:2]) == (columns - 1, 0)
    assert family.start[2] == pytest.approx(math.pi)


def test_source_lights_cover_every_room_and_corridor(family):
    """13 source lights; each narrow room and the large room has one, and no position the body
    can reach is more than 30 cm along free space from one of them."""
    from fb_controller.rover import load_rover
    from fb_sim.acceptance import DEFAULT_COVERAGE_RADIUS
    from fb_sim.routes import FreeSpace

    lights = family.task("source").lights
    assert lights.shape == (13, 2)
    space = FreeSpace(family, load_rover().radius)
    reachable = np.isfinite(space.distances([space.start_node])[0])
    for room, cells in ROOMS[family.name].items():
        assert any(cell_of(p) in cells for p in lights), room
    # every position the body can reach is within the coverage check's radius (30 cm)
    assert space.distance_to_points(lights)[reachable].max() <= DEFAULT_COVERAGE_RADIUS


def test_consecutive_trail_lights_are_mostly_out_of_sight(family):
    """Walls hide a trail's next light from the one just reached: on every trail from light 1
    to light 2; in fb-family-1 in 16 of the 18 pairs (T2's last two lie in the open large room),
    in fb-family-2 in all 18. The first light is hidden from the start on 4 of 6 trails (the
    others: down the bottom corridor)."""
    from fb_sim.geometry import line_of_sight

    visible_pairs = 0
    hidden_first = 0
    for name in family.target_task_names:
        lights = family.task(name).lights
        visible = line_of_sight(lights[:-1], lights[1:], family.walls)
        assert not visible[0], name
        visible_pairs += int(visible.sum())
        hidden_first += not line_of_sight(np.array(family.start[:2]), lights[0], family.walls)
    assert visible_pairs == (2 if family.name == "fb-family-1" else 0)
    assert hidden_first == 4


def test_trails_are_short_enough(shipped_arena):
    """Each trail's lights are within 3 m of path of each other and the start (a crude bound:
    the Manhattan length through the light sequence; full speed covers 5 m in an episode)."""
    for name in shipped_arena.target_task_names:
        points = np.vstack([shipped_arena.start[:2], shipped_arena.task(name).lights])
        length = np.abs(np.diff(points, axis=0)).sum()
        assert length < 3.0, (name, length)
