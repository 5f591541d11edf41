"""Validated configuration files: YAML into plain data, with errors naming file, field and rule.

Every package of fb reads its configuration (rover, arena, evolution presets) through this module,
so that a bad file is always refused the same way: one `ConfigError` whose message names the file,
the field path (``tasks.T3.trail[2]``) and what is allowed there.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

import yaml


class ConfigError(ValueError):
    """A configuration file is missing, unreadable or breaks a rule; the message says which."""

    def __init__(self, source: str, field: str, problem: str, *, where: str = "") -> None:
        """`where` replaces the field in the message when the place is not a field (e.g.
        ``line 3, column 5`` of a file that is not valid YAML)."""
        self.source = source
        self.field = field
        self.problem = problem
        where = where or (f"field '{field}'" if field else "top level")
        super().__init__(f"{source}: {where}: {problem}")


def field_path(parent: str, key: str | int) -> str:
    """The path of a child field: ``field_path("tasks.T3", "trail") == "tasks.T3.trail"``,
    ``field_path("tasks.T3.trail", 2) == "tasks.T3.trail[2]"``."""
    if isinstance(key, int):
        return f"{parent}[{key}]"
    return f"{parent}.{key}" if parent else str(key)


def load_yaml(path: str | Path) -> Any:
    """Read a YAML file into plain data; a missing, unreadable or unparsable file: ConfigError."""
    source = str(path)
    try:
        text = Path(path).read_text(encoding="utf-8")
    except OSError as error:
        raise ConfigError(
            source, "", f"cannot read the file ({error.strerror or error})"
        ) from error
    except UnicodeDecodeError as error:
        raise ConfigError(
            source, "", f"not a text file (not UTF-8: byte {error.start} is not valid)"
        ) from error
    try:
        return yaml.safe_load(text)
    except yaml.YAMLError as error:
        where, problem = yaml_problem(error, text)
        raise ConfigError(source, "", f"not valid YAML: {problem}", where=where) from error


def yaml_problem(error: yaml.YAMLError, text: str) -> tuple[str, str]:
    """PyYAML's error as (``line L, column C``, its problem in one line); PyYAML's own message
    spans several lines (context, the offending line, a caret) and names no file."""
    mark = getattr(error, "problem_mark", None)
    problem = getattr(error, "problem", None)
    if isinstance(error, yaml.reader.ReaderError):  # a character YAML does not allow
        mark = yaml.Mark(
            "",
            error.position,
            text.count("\n", 0, error.position),
            error.position - (text.rfind("\n", 0, error.position) + 1),
            None,
            0,  # no buffer, so no pointer into it (only line and column are read)
        )
        problem = f"unacceptable character #x{error.character:04x}: {error.reason}"
    where = "" if mark is None else f"line {mark.line + 1}, column {mark.column + 1}"
    return where, " ".join(str(problem or error).split())


class ConfigReader:
    """Checks of one file's values; each check returns the value or raises ConfigError.

    `source` is the file name quoted in every error; `path` arguments are field paths.
    """

    def __init__(self, source: str | Path) -> None:
        self.source = str(source)

    def error(self, path: str, problem: str) -> ConfigError:
        """A ConfigError for this file (to raise after a check of one's own)."""
        return ConfigError(self.source, path, problem)

    def mapping(
        self,
        value: Any,
        path: str,
        required: Iterable[str] = (),
        optional: Iterable[str] = (),
        any_keys: bool = False,
    ) -> dict[str, Any]:
        """A mapping with string keys, all `required` present and (unless `any_keys`) no key
        outside `required` and `optional`."""
        if not isinstance(value, Mapping):
            raise self.error(path, f"must be a mapping, got {_kind(value)}")
        required = list(required)
        allowed = set(required) | set(optional)
        for key in value:
            if not isinstance(key, str):
                raise self.error(path, f"keys must be strings, got {key!r}")
        missing = [key for key in required if key not in value]
        if missing:
            raise self.error(path, f"missing required key(s) {', '.join(missing)}")
        if not any_keys:
            unknown = [key for key in value if key not in allowed]
            if unknown:
                raise self.error(
                    path,
                    f"unknown key(s) {', '.join(map(str, unknown))}; "
                    f"allowed: {', '.join(sorted(allowed))}",
                )
        return dict(value)

    def sequence(
        self,
        value: Any,
        path: str,
        length: int | None = None,
        min_length: int | None = None,
        max_length: int | None = None,
    ) -> list[Any]:
        """A list (YAML sequence), optionally of an exact or bounded length."""
        if not isinstance(value, list | tuple):
            raise self.error(path, f"must be a list, got {_kind(value)}")
        n = len(value)
        if length is not None and n != length:
            raise self.error(path, f"must have exactly {length} entries, got {n}")
        if min_length is not None and n < min_length:
            raise self.error(path, f"must have at least {min_length} entries, got {n}")
        if max_length is not None and n > max_length:
            raise self.error(path, f"must have at most {max_length} entries, got {n}")
        return list(value)

    def number(
        self,
        value: Any,
        path: str,
        minimum: float | None = None,
        maximum: float | None = None,
        min_inclusive: bool = True,
        max_inclusive: bool = True,
    ) -> float:
        """A finite real number (int or float, not bool) within the given bounds."""
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise self.error(path, f"must be a number, got {_kind(value)}")
        number = float(value)
        if not math.isfinite(number):
            raise self.error(path, f"must be a finite number, got {value!r}")
        self._check_range(number, path, minimum, maximum, min_inclusive, max_inclusive)
        return number

    def integer(
        self, value: Any, path: str, minimum: int | None = None, maximum: int | None = None
    ) -> int:
        """An integer (not bool, not a float) within the given inclusive bounds."""
        if isinstance(value, bool) or not isinstance(value, int):
            raise self.error(path, f"must be an integer, got {_kind(value)}")
        self._check_range(value, path, minimum, maximum, True, True)
        return int(value)

    def string(self, value: Any, path: str, choices: Iterable[str] | None = None) -> str:
        """A non-empty string, optionally one of `choices`."""
        if not isinstance(value, str) or not value:
            raise self.error(path, f"must be a non-empty string, got {_kind(value)}")
        if choices is not None:
            choices = list(choices)
            if value not in choices:
                raise self.error(path, f"must be one of {', '.join(choices)}, got {value!r}")
        return value

    def boolean(self, value: Any, path: str) -> bool:
        """true or false."""
        if not isinstance(value, bool):
            raise self.error(path, f"must be true or false, got {_kind(value)}")
        return value

    def numbers(self, value: Any, path: str, length: int, **bounds: Any) -> tuple[float, ...]:
        """A list of exactly `length` finite numbers, each within `bounds` (as for `number`)."""
        items = self.sequence(value, path, length=length)
        return tuple(
            self.number(item, field_path(path, i), **bounds) for i, item in enumerate(items)
        )

    def _check_range(
        self,
        number: float,
        path: str,
        minimum: float | None,
        maximum: float | None,
        min_inclusive: bool,
        max_inclusive: bool,
    ) -> None:
        low_ok = minimum is None or (number >= minimum if min_inclusive else number > minimum)
        high_ok = maximum is None or (number <= maximum if max_inclusive else number < maximum)
        if low_ok and high_ok:
            return
        low = "-inf" if minimum is None else f"{minimum:g}"
        high = "inf" if maximum is None else f"{maximum:g}"
        interval = (
            ("[" if min_inclusive else "(") + f"{low}, {high}" + ("]" if max_inclusive else ")")
        )
        raise self.error(path, f"must be in {interval}, got {number:g}")


def _kind(value: Any) -> str:
    if value is None:
        return "nothing (null)"
    if isinstance(value, bool):
        return f"a boolean ({value})"
    if isinstance(value, str):
        return f"a string ({value!r})"
    if isinstance(value, Mapping):
        return "a mapping"
    if isinstance(value, list | tuple):
        return "a list"
    return f"{type(value).__name__} ({value!r})"
