"""The config helper's errors and the atomic writer."""

import math

import pytest

from fb_common.config import ConfigError, ConfigReader, field_path, load_yaml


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


def test_atomic_write_replaces_whole_or_not_at_all(tmp_path, monkeypatch):
    import fb_common.files as files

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


@pytest.mark.parametrize("umask, mode", [(0o022, 0o644), (0o002, 0o664), (0o077, 0o600)])
def test_atomic_write_gives_the_umasks_permissions_like_an_ordinary_file(tmp_path, umask, mode):
    import os
    import stat

    import fb_common.files as files

    before = os.umask(umask)
    try:
        files.atomic_write_text(tmp_path / "atomic.txt", "x")
        (tmp_path / "ordinary.txt").write_text("x")
    finally:
        os.umask(before)
    got = stat.S_IMODE((tmp_path / "atomic.txt").stat().st_mode)
    assert got == stat.S_IMODE((tmp_path / "ordinary.txt").stat().st_mode) == mode, oct(got)
