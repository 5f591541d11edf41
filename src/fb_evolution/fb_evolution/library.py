"""The ancestor library: family ancestors of many source-stage runs in one SQLite file.

A finished source stage leaves two *ancestor sets* in its run directory (`ancestors/EMO.npz`,
`ancestors/ESO.npz`: genomes X (n, 55) and fitness F (n, m) in the paper's sign). The library
keeps such sets with their provenance (arena file and maze hashes, source task and its lights,
seed, commit, run directory, the run's config), so that a later target stage on a new task can
be seeded from the most related stored set (`evolve --ancestors auto`; the rules that choose it,
the generation-0 probe among them, are fb_evolution.choice).

Only the standard library's sqlite3. Genomes and fitness are float64 little-endian BLOBs (an
exact round trip), lights and config JSON; every write is one transaction, so an interrupted
`add` leaves nothing half-written. The schema (version `SCHEMA_VERSION`) is in the package
README and in `_SCHEMA` below. The `library` executable (fb_evolution.library_cli) lists, adds,
shows, probes and removes sets.
"""

from __future__ import annotations

import hashlib
import json
import sqlite3
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from fb_common.config import ConfigError
from fb_controller.genome import GENOME_LENGTH
from fb_sim.arena import Arena, load_arena

SCHEMA_VERSION = 1
APPLICATION = "fb ancestor library"
ANCESTRIES = ("EMO", "ESO", "EMO-CMA")
"""The ancestor sets a run may have (ancestors/<ancestry>.npz; EMO-CMA: source.algorithms
with mo-cma-es), each stored by `sets_from_run`."""
_FLOAT = np.dtype("<f8")

_SCHEMA = """
CREATE TABLE meta (
    key TEXT PRIMARY KEY,
    value TEXT NOT NULL
);
CREATE TABLE ancestor_sets (
    id INTEGER PRIMARY KEY,
    name TEXT NOT NULL UNIQUE,
    ancestry TEXT NOT NULL,
    objectives TEXT NOT NULL,        -- JSON list of objective names, F's columns
    size INTEGER NOT NULL,           -- genomes in the set (rows of `genomes`)
    genome_length INTEGER NOT NULL,
    source_task TEXT NOT NULL,
    source_lights TEXT NOT NULL,     -- JSON [[x, y], ...], m
    arena_name TEXT NOT NULL,
    arena_sha256 TEXT NOT NULL,      -- the arena (family) file's bytes
    maze_sha256 TEXT NOT NULL,       -- maze_sha256(): walls, start, episode rules, no tasks
    stage TEXT NOT NULL,
    seed INTEGER NOT NULL,
    git_commit TEXT NOT NULL,
    run_dir TEXT NOT NULL,
    config TEXT NOT NULL,            -- JSON of the run's config.yaml
    created TEXT NOT NULL            -- ISO 8601
);
CREATE INDEX ancestor_sets_by_maze ON ancestor_sets (maze_sha256);
CREATE TABLE genomes (
    set_id INTEGER NOT NULL REFERENCES ancestor_sets (id) ON DELETE CASCADE,
    idx INTEGER NOT NULL,            -- row of X and F
    x BLOB NOT NULL,                 -- genome_length float64, little-endian
    f BLOB NOT NULL,                 -- len(objectives) float64, little-endian, paper's sign
    PRIMARY KEY (set_id, idx)
);
"""

_COLUMNS = (
    "name",
    "ancestry",
    "objectives",
    "size",
    "genome_length",
    "source_task",
    "source_lights",
    "arena_name",
    "arena_sha256",
    "maze_sha256",
    "stage",
    "seed",
    "git_commit",
    "run_dir",
    "config",
    "created",
)


class LibraryError(Exception):
    """A library file that cannot be used, an unknown or duplicate set name, a run without
    ancestors, no set for a maze: the message says which and what to do."""


def maze_sha256(arena: Arena) -> str:
    """sha256 (hex) of the canonical JSON of the maze alone: walls, start, step_duration,
    max_steps, light_reward; not the tasks, so a family file with other trails on the same maze
    has the same maze hash (and its source-stage ancestors are comparable)."""
    maze = {
        "walls": np.asarray(arena.walls, dtype=np.float64).tolist(),
        "start": [float(v) for v in arena.start],
        "step_duration": float(arena.step_duration),
        "max_steps": int(arena.max_steps),
        "light_reward": float(arena.light_reward),
    }
    text = json.dumps(maze, sort_keys=True, separators=(",", ":"), allow_nan=False)
    return hashlib.sha256(text.encode()).hexdigest()


def _frozen_array(value: Any, what: str, ndim: int) -> np.ndarray:
    array = np.array(value, dtype=np.float64, copy=True, order="C")
    if array.ndim != ndim:
        raise LibraryError(f"{what} must be a {ndim}-D array, got shape {array.shape}")
    array.flags.writeable = False
    return array


@dataclass(frozen=True, eq=False)
class AncestorSet:
    """One stored set of family ancestors and where it came from.

    X (n, 55) genomes; F (n, m) fitness in the paper's sign (as in ancestors/*.npz), columns
    `objectives`; source_lights (L, 2) m, the source task's lights. The arrays are read-only
    float64 copies.
    """

    name: str
    ancestry: str
    objectives: tuple[str, ...]
    X: np.ndarray
    F: np.ndarray
    source_task: str
    source_lights: np.ndarray
    arena_name: str
    arena_sha256: str
    maze_sha256: str
    stage: str
    seed: int
    commit: str
    run_dir: str
    config: dict[str, Any] = field(repr=False)
    created: str = ""

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name.strip():
            raise LibraryError(f"an ancestor set needs a non-empty name, got {self.name!r}")
        object.__setattr__(self, "objectives", tuple(str(o) for o in self.objectives))
        X = _frozen_array(self.X, f"set {self.name!r}: X", 2)
        F = _frozen_array(self.F, f"set {self.name!r}: F", 2)
        lights = _frozen_array(
            np.reshape(self.source_lights, (-1, 2)), f"set {self.name!r}: source_lights", 2
        )
        if X.shape[0] < 1 or X.shape[1] != GENOME_LENGTH:
            raise LibraryError(
                f"set {self.name!r}: X must be (n >= 1, {GENOME_LENGTH}), got {X.shape}"
            )
        if F.shape != (X.shape[0], len(self.objectives)):
            raise LibraryError(
                f"set {self.name!r}: F must be (n, m) = ({X.shape[0]}, "
                f"{len(self.objectives)}) for objectives {self.objectives}, got "
                f"{F.shape}"
            )
        if not np.all(np.isfinite(X)):
            raise LibraryError(f"set {self.name!r}: X holds a NaN or infinity")
        object.__setattr__(self, "X", X)
        object.__setattr__(self, "F", F)
        object.__setattr__(self, "source_lights", lights)
        object.__setattr__(self, "seed", int(self.seed))
        object.__setattr__(self, "config", dict(self.config))

    def __len__(self) -> int:
        return int(self.X.shape[0])


def set_name(
    arena_name: str, source_task: str, ancestry: str, seed: int, prefix: str | None = None
) -> str:
    """The library name of a run's set: "<prefix>/<ancestry>/seed<seed>", the prefix being
    "<arena name>/<source task>" unless given (e.g. "fb-family-1/source/EMO/seed2015")."""
    prefix = f"{arena_name}/{source_task}" if prefix is None else prefix.rstrip("/")
    return f"{prefix}/{ancestry}/seed{seed}"


def _blob(array: np.ndarray) -> bytes:
    return np.ascontiguousarray(array, dtype=_FLOAT).tobytes()


def _unblob(data: bytes, length: int, what: str) -> np.ndarray:
    if len(data) != length * _FLOAT.itemsize:
        raise LibraryError(f"{what}: a BLOB of {len(data)} bytes, expected {length} float64")
    return np.frombuffer(data, dtype=_FLOAT).astype(np.float64)


class AncestorLibrary:
    """An SQLite file of ancestor sets; a context manager (closes the connection).

    AncestorLibrary(path) creates the file and its schema if missing, or in an empty file
    (`create=False`: a missing file is a LibraryError instead, and so is a file without the
    schema). `readonly=True` (the read commands: list, show, probe, `auto`'s candidates) opens
    the file read-only, so nothing is ever written into it (no schema, no journal). A file that
    is not an ancestor library, a truncated one (not a whole number of pages, or fewer than
    its header counts: SQLite itself would read the missing bytes as zeros), or one written by
    a newer schema, is refused with a LibraryError.
    """

    def __init__(self, path: str | Path, create: bool = True, readonly: bool = False) -> None:
        self.path = Path(path)
        self.create = create and not readonly
        if self.path.is_dir():
            raise LibraryError(f"{self.path}: is a directory, not an ancestor library file")
        if not self.create and not self.path.is_file():
            raise LibraryError(f"{self.path}: no such ancestor library file")
        try:
            if readonly:
                uri = f"{self.path.resolve().as_uri()}?mode=ro"
                self._db = sqlite3.connect(uri, uri=True, isolation_level=None, timeout=30.0)
            else:
                self._db = sqlite3.connect(self.path, isolation_level=None, timeout=30.0)
        except sqlite3.Error as error:
            raise LibraryError(f"{self.path}: cannot open the library: {error}") from error
        try:
            self._db.execute("PRAGMA foreign_keys = ON")
            self._check_whole()
            self._check_or_create()
        except sqlite3.DatabaseError as error:
            self._db.close()
            if getattr(error, "sqlite_errorname", "") == "SQLITE_CORRUPT":
                raise LibraryError(
                    f"{self.path}: a damaged ancestor library ({error}: the file was "
                    f"truncated or overwritten); restore it from a copy"
                ) from error
            raise LibraryError(f"{self.path}: not an ancestor library ({error})") from error
        except BaseException:
            self._db.close()
            raise

    # --- connection ----------------------------------------------------------------------

    @contextmanager
    def _transaction(self) -> Iterator[sqlite3.Connection]:
        """One write transaction: committed at the end, rolled back on any exception."""
        with self._db:
            self._db.execute("BEGIN IMMEDIATE")
            yield self._db

    def _tables(self) -> set[str]:
        return {
            row[0]
            for row in self._db.execute("SELECT name FROM sqlite_master WHERE type = 'table'")
        }

    def _check_whole(self) -> None:
        """LibraryError for a truncated file: SQLite writes whole pages and its header counts
        them, but it reads a short last page as zeros (a stored fitness of 0.3305 came back as
        1.2e-304 from a file missing its last byte). Checked in a read transaction, so that no
        writer is changing the file meanwhile."""
        with self._db:
            self._db.execute("BEGIN")
            self._tables()  # takes the shared lock
            page_size = int(self._db.execute("PRAGMA page_size").fetchone()[0])
            pages = int(self._db.execute("PRAGMA page_count").fetchone()[0])
            size = self.path.stat().st_size
        if size % page_size or size < pages * page_size:
            raise LibraryError(
                f"{self.path}: a damaged ancestor library: {size} bytes, not the whole "
                f"{page_size}-byte pages it should hold ({pages} pages: {pages * page_size} "
                f"bytes; the file was truncated); restore it from a copy"
            )

    def _check_or_create(self) -> None:
        if not self._tables() and not self.create:
            size = self.path.stat().st_size
            raise LibraryError(
                f"{self.path}: "
                + ("an empty file (0 bytes)" if size == 0 else "an SQLite file without tables")
                + ", not an ancestor library (`library add` or `evolve --library` make one)"
            )
        if not self._tables():
            with self._transaction() as db:
                if not self._tables():  # another process may have created it meanwhile
                    for statement in _SCHEMA.split(";"):
                        if statement.strip():
                            db.execute(statement)
                    db.executemany(
                        "INSERT INTO meta (key, value) VALUES (?, ?)",
                        [
                            ("application", APPLICATION),
                            ("schema_version", str(SCHEMA_VERSION)),
                            ("created", datetime.now(UTC).isoformat()),
                        ],
                    )
        if "meta" not in self._tables():
            raise LibraryError(
                f"{self.path}: an SQLite file but not an ancestor library (no meta table)"
            )
        meta = dict(self._db.execute("SELECT key, value FROM meta"))
        if meta.get("application") != APPLICATION:
            raise LibraryError(
                f"{self.path}: an SQLite file but not an ancestor library "
                f"(application {meta.get('application')!r})"
            )
        try:
            version = int(meta.get("schema_version", ""))
        except ValueError:
            raise LibraryError(
                f"{self.path}: unreadable schema version {meta.get('schema_version')!r}"
            ) from None
        if version > SCHEMA_VERSION:
            raise LibraryError(
                f"{self.path}: library schema version {version} is newer than "
                f"this fb_evolution's ({SCHEMA_VERSION}): update fb to read it"
            )
        if version < 1:
            raise LibraryError(f"{self.path}: invalid schema version {version}")

    def close(self) -> None:
        self._db.close()

    def __enter__(self) -> AncestorLibrary:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # --- the sets ------------------------------------------------------------------------

    def add(self, ancestor_set: AncestorSet, replace: bool = False) -> int:
        """Store a set; -> its row id. A name already stored is a LibraryError unless
        `replace` (the old set is then removed in the same transaction)."""
        return self.add_all([ancestor_set], replace)[0]

    def add_all(self, sets: Sequence[AncestorSet], replace: bool = False) -> list[int]:
        """Store every set of `sets` in one transaction: all of them or, on any error (a name
        already stored and not `replace`, an interruption), none; -> their row ids."""
        with self._transaction() as db:
            return [self._insert(db, s, replace) for s in sets]

    def _insert(self, db: sqlite3.Connection, s: AncestorSet, replace: bool) -> int:
        row = (
            s.name,
            s.ancestry,
            json.dumps(list(s.objectives)),
            len(s),
            s.X.shape[1],
            s.source_task,
            json.dumps(s.source_lights.tolist()),
            s.arena_name,
            s.arena_sha256,
            s.maze_sha256,
            s.stage,
            s.seed,
            s.commit,
            s.run_dir,
            json.dumps(s.config, sort_keys=False, default=str),
            s.created or datetime.now(UTC).isoformat(),
        )
        old = db.execute("SELECT id FROM ancestor_sets WHERE name = ?", (s.name,)).fetchone()
        if old is not None:
            if not replace:
                raise LibraryError(
                    f"{self.path}: a set named {s.name!r} is already stored; "
                    f"remove it first or replace it"
                )
            db.execute("DELETE FROM ancestor_sets WHERE id = ?", (old[0],))
        cursor = db.execute(
            f"INSERT INTO ancestor_sets ({', '.join(_COLUMNS)}) "
            f"VALUES ({', '.join('?' * len(_COLUMNS))})",
            row,
        )
        assert cursor.lastrowid is not None  # an INSERT sets it
        set_id = int(cursor.lastrowid)
        db.executemany(
            "INSERT INTO genomes (set_id, idx, x, f) VALUES (?, ?, ?, ?)",
            (
                (set_id, i, _blob(x), _blob(f))
                for i, (x, f) in enumerate(zip(s.X, s.F, strict=True))
            ),
        )
        return set_id

    def names(self, maze: str | None = None) -> list[str]:
        """The stored names in insertion order; with `maze`, only the sets of that maze hash."""
        if maze is None:
            rows = self._db.execute("SELECT name FROM ancestor_sets ORDER BY id")
        else:
            rows = self._db.execute(
                "SELECT name FROM ancestor_sets WHERE maze_sha256 = ? ORDER BY id", (maze,)
            )
        return [row[0] for row in rows]

    def info(self) -> list[dict[str, Any]]:
        """Per set (insertion order) its provenance and genome count, no genomes nor config:
        keys id, name, ancestry, objectives, count, genome_length, source_task, source_lights,
        arena_name, arena_sha256, maze_sha256, stage, seed, commit, run_dir, created."""
        columns = [c for c in _COLUMNS if c != "config"]
        out = []
        for row in self._db.execute(
            f"SELECT id, {', '.join(columns)} FROM ancestor_sets ORDER BY id"
        ):
            record = dict(zip(["id", *columns], row, strict=True))
            record["objectives"] = json.loads(record["objectives"])
            record["source_lights"] = json.loads(record["source_lights"])
            record["count"] = record.pop("size")
            record["commit"] = record.pop("git_commit")
            out.append(record)
        return out

    def _unknown(self, name: str) -> LibraryError:
        known = self.names()
        listing = ", ".join(known) if known else "none: the library is empty"
        return LibraryError(f"{self.path}: no ancestor set named {name!r}; known sets: {listing}")

    def load(self, name: str) -> AncestorSet:
        """The set called `name`; LibraryError listing the known names if there is none."""
        row = self._db.execute(
            f"SELECT id, {', '.join(_COLUMNS)} FROM ancestor_sets WHERE name = ?", (name,)
        ).fetchone()
        if row is None:
            raise self._unknown(name)
        return self._from_row(row)

    def load_all(self, maze: str | None = None) -> list[AncestorSet]:
        """Every set in insertion order; with `maze`, only the sets of that maze hash."""
        query = f"SELECT id, {', '.join(_COLUMNS)} FROM ancestor_sets"
        if maze is None:
            rows = self._db.execute(query + " ORDER BY id").fetchall()
        else:
            rows = self._db.execute(
                query + " WHERE maze_sha256 = ? ORDER BY id", (maze,)
            ).fetchall()
        return [self._from_row(row) for row in rows]

    def _from_row(self, row: tuple[Any, ...]) -> AncestorSet:
        set_id, *values = row
        r = dict(zip(_COLUMNS, values, strict=True))
        objectives = tuple(json.loads(r["objectives"]))
        genomes = self._db.execute(
            "SELECT idx, x, f FROM genomes WHERE set_id = ? ORDER BY idx", (set_id,)
        ).fetchall()
        what = f"{self.path}: set {r['name']!r}"
        if [g[0] for g in genomes] != list(range(r["size"])):
            raise LibraryError(f"{what}: {len(genomes)} genome rows, expected {r['size']}")
        X = np.stack([_unblob(g[1], r["genome_length"], what) for g in genomes])
        F = np.stack([_unblob(g[2], len(objectives), what) for g in genomes])
        return AncestorSet(
            name=r["name"],
            ancestry=r["ancestry"],
            objectives=objectives,
            X=X,
            F=F,
            source_task=r["source_task"],
            source_lights=np.array(json.loads(r["source_lights"]), dtype=np.float64),
            arena_name=r["arena_name"],
            arena_sha256=r["arena_sha256"],
            maze_sha256=r["maze_sha256"],
            stage=r["stage"],
            seed=int(r["seed"]),
            commit=r["git_commit"],
            run_dir=r["run_dir"],
            config=json.loads(r["config"]),
            created=r["created"],
        )

    def remove(self, name: str) -> None:
        """Delete the set called `name` and its genomes; LibraryError if there is none."""
        with self._transaction() as db:
            if db.execute("DELETE FROM ancestor_sets WHERE name = ?", (name,)).rowcount == 0:
                raise self._unknown(name)


# --- from a run directory ------------------------------------------------------------------


def sets_from_run(run_dir: Path, prefix: str | None = None) -> list[AncestorSet]:
    """The EMO and ESO sets of a finished source stage: run_dir/ancestors/{EMO,ESO}.npz with
    provenance from config.yaml and provenance.json (commit, arena file and its sha256).

    Names by `set_name` (prefix "<arena name>/<source task>" unless given). LibraryError if the
    directory is not a run, the run has no ancestors yet, or its arena file changed since."""
    from fb_evolution.experiment import load_run_config

    run_dir = Path(run_dir)
    config_file = run_dir / "config.yaml"
    if not config_file.is_file():
        raise LibraryError(f"{run_dir}: not a run directory (no config.yaml)")
    try:
        config = load_run_config(config_file)
    except ConfigError as error:
        raise LibraryError(str(error)) from error
    config_data = yaml.safe_load(config_file.read_text())
    provenance_file = run_dir / "provenance.json"
    provenance = json.loads(provenance_file.read_text()) if provenance_file.is_file() else {}
    arena_file = provenance.get("arena_file") or config.arena_file
    try:
        arena = load_arena(arena_file) if arena_file else load_arena()
    except ConfigError as error:
        raise LibraryError(f"{run_dir}: cannot load the run's arena: {error}") from error
    recorded = provenance.get("arena_sha256")
    if recorded and recorded != arena.sha256:
        raise LibraryError(
            f"{run_dir}: the arena file {arena.source_file} changed since the run "
            f"(sha256 {arena.sha256[:12]}..., the run recorded {recorded[:12]}...)"
        )
    lights = arena.task(config.source.task).lights
    found = []
    for ancestry in ANCESTRIES:
        path = run_dir / "ancestors" / f"{ancestry}.npz"
        if not path.is_file():
            continue
        with np.load(path) as data:
            X, F = np.array(data["X"]), np.array(data["F"])
            objectives = tuple(str(o) for o in data["objectives"])
        created = datetime.fromtimestamp(path.stat().st_mtime, UTC).isoformat()
        found.append(
            AncestorSet(
                name=set_name(arena.name, config.source.task, ancestry, config.seed, prefix),
                ancestry=ancestry,
                objectives=objectives,
                X=X,
                F=F,
                source_task=config.source.task,
                source_lights=lights,
                arena_name=arena.name,
                arena_sha256=arena.sha256,
                maze_sha256=maze_sha256(arena),
                stage="source",
                seed=config.seed,
                commit=str(provenance.get("commit", "unknown")),
                run_dir=str(run_dir.resolve()),
                config=config_data,
                created=created,
            )
        )
    if not found:
        raise LibraryError(
            f"{run_dir}: no family ancestors yet (ancestors/EMO.npz, "
            f"ancestors/ESO.npz): the run's source stage has not finished"
        )
    return found


def no_sets_message(library: AncestorLibrary, arena: Arena) -> str:
    """Why a library has nothing for an arena: its maze hash, and the mazes it does hold."""
    mazes: dict[str, int] = {}
    for record in library.info():
        mazes[record["maze_sha256"]] = mazes.get(record["maze_sha256"], 0) + 1
    held = ", ".join(f"{m[:12]} ({k} sets)" for m, k in mazes.items()) or "none (empty)"
    return (
        f"{library.path} holds no ancestor set for the maze of arena {arena.name!r} "
        f"(maze sha256 {maze_sha256(arena)[:12]}); mazes in the library: {held}. Fill it "
        f"with `evolve --library FILE` or `library add FILE RUN_DIR` on this maze"
    )


__all__ = [
    "SCHEMA_VERSION",
    "AncestorLibrary",
    "AncestorSet",
    "LibraryError",
    "maze_sha256",
    "no_sets_message",
    "set_name",
    "sets_from_run",
]
