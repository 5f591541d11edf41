"""The config helper's errors and the rover file."""

import math

import pytest

from fb_controller.config import ConfigError, ConfigReader, field_path, load_yaml
from fb_controller.rover import load_rover


def test_field_paths():
    assert field_path("", "tasks") == "tasks"
    assert field_path("tasks", "T3") == "tasks.T3"
    assert field_path("tasks.T3.trail", 2) == "tasks.T3.trail[2]"


def test_reader_checks_name_file_field_and_rule():
    check = ConfigReader("some.yaml")
    with pytest.raises(ConfigError) as error:
        check.number(-1.0, "episode.step_duration", minimum=0.0, min_inclusive=False)
    message = str(error.value)
    assert "some.yaml" in message and "episode.step_duration" in message and "(0, inf]" in message
    assert error.value.field == "episode.step_duration" and error.value.source == "some.yaml"
    with pytest.raises(ConfigError, match="must be a number"):
        check.number(True, "x")
    with pytest.raises(ConfigError, match="finite"):
        check.number(math.nan, "x")
    with pytest.raises(ConfigError, match="integer"):
        check.integer(2.0, "n")
    with pytest.raises(ConfigError, match="missing required key"):
        check.mapping({"a": 1}, "top", required=("a", "b"))
    with pytest.raises(ConfigError, match="unknown key"):
        check.mapping({"a": 1, "c": 2}, "top", required=("a",))
    with pytest.raises(ConfigError, match="exactly 4"):
        check.sequence([1, 2], "walls[0]", length=4)
    with pytest.raises(ConfigError, match="one of"):
        check.string("x", "kind", choices=("source", "target"))
    assert check.numbers([1, 2.5], "p", length=2) == (1.0, 2.5)


def test_load_yaml_errors(tmp_path):
    with pytest.raises(ConfigError, match="cannot read"):
        load_yaml(tmp_path / "missing.yaml")
    bad = tmp_path / "bad.yaml"
    bad.write_text("a: [1, 2\n")
    with pytest.raises(ConfigError, match=r"bad\.yaml.*not valid YAML"):
        load_yaml(bad)
    # one line: file, line and column, PyYAML's problem (its own text spans several lines)
    for content, where, problem in (
        ("a: 1\nb:\n  c: d: e\n", "line 3, column 7", "mapping values are not allowed here"),
        ("a: 1\n- b\n", "line 2, column 1", "expected <block end>, but found '-'"),
        (
            "x: 1\n\x00y\n",
            "line 2, column 1",
            "unacceptable character #x0000: special characters are not allowed",
        ),
    ):
        bad.write_text(content)
        with pytest.raises(ConfigError) as error:
            load_yaml(bad)
        assert str(error.value) == f"{bad}: {where}: not valid YAML: {problem}"
    bad.write_bytes(b"a: \xff\n")
    with pytest.raises(ConfigError) as error:
        load_yaml(bad)
    assert str(error.value) == f"{bad}: top level: not a text file (not UTF-8: byte 3 is not valid)"


def test_shipped_rover_is_the_papers():
    rover = load_rover()
    assert rover.body_diameter == 0.055 and rover.radius == 0.0275
    assert rover.wheelbase == 0.055 and rover.max_wheel_speed == 0.005
    assert rover.ir.count == 8 and rover.ir.range == 0.075
    assert rover.light.count == 8 and rover.light.range == 1.0
    assert rover.ir.fov == pytest.approx(math.radians(6))
    assert rover.light.fov == pytest.approx(math.radians(30))
    assert rover.ir.angles[2] == pytest.approx(math.pi / 2)
    assert rover.input_count == 16


def test_bad_rover_file_names_the_field(tmp_path):
    path = tmp_path / "rover.yaml"
    path.write_text(
        "body_diameter: 0.055\nwheel_diameter: 0.01\nwheelbase: 0.055\nmax_wheel_speed: 0\n"
        "ir: {count: 8, range: 0.075, fov_deg: 6}\nlight: {count: 8, range: 1.0, fov_deg: 30}\n"
    )
    with pytest.raises(ConfigError, match=r"rover.yaml: field 'max_wheel_speed'"):
        load_rover(path)
    path.write_text(path.read_text().replace("max_wheel_speed: 0\n", "max_wheel_speed: 0.005\n"))
    assert load_rover(path).max_wheel_speed == 0.005
    path.write_text(path.read_text().replace("count: 8, range: 1.0", "count: 8.5, range: 1.0"))
    with pytest.raises(ConfigError, match=r"field 'light.count'"):
        load_rover(path)


def test_atomic_write_replaces_whole_or_not_at_all(tmp_path, monkeypatch):
    import fb_controller.files as files

    target = tmp_path / "sub" / "f.txt"
    files.atomic_write_text(target, "first")
    files.atomic_write_text(target, "second")
    assert target.read_text() == "second"

    def broken(*args):
        raise KeyboardInterrupt

    monkeypatch.setattr(files.os, "replace", broken)
    with pytest.raises(KeyboardInterrupt):
        files.atomic_write_bytes(target, b"third")
    assert target.read_text() == "second"
    assert [p.name for p in target.parent.iterdir()] == ["f.txt"]  # no temporary left
