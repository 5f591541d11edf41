"""Genome files: what `evolve` writes for the best controllers and the controller node reads.

A genome file is JSON (`.json`) or YAML (any other name) holding either a list of genes or a
mapping with a `genes` list (other keys, e.g. task, seed, fitness, are kept for the reader but
ignored here). Every way a file can fail to be a genome is a GenomeError whose message is one
line: the file, then what is wrong with it.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
import yaml

from fb_common.files import atomic_write_text
from fb_controller.genome import GENOME_LENGTH, GenomeError, validate_genomes

EXPECTED = f"expected a list of {GENOME_LENGTH} genes or a mapping with a 'genes' list"


def _yaml_problem(error: yaml.YAMLError) -> str:
    """PyYAML's error in a few words: its problem and where (its own text spans lines)."""
    problem = getattr(error, "problem", None) or type(error).__name__
    mark = getattr(error, "problem_mark", None)
    where = f"line {mark.line + 1}, column {mark.column + 1}: " if mark is not None else ""
    return f"{where}{problem}"


def _held(data: Any) -> str:
    """What a parsed file holds instead of a genome, in words."""
    if isinstance(data, dict):
        return "a mapping without a 'genes' list"
    if data is None:
        return "nothing"
    return {str: "a text", bool: "a boolean", int: "a number", float: "a number"}.get(
        type(data), f"a {type(data).__name__}"
    )


def load_genome_file(path: Path) -> npt.NDArray[np.float64]:
    """Read and validate one genome, (55,) float64; GenomeError (one line, naming the file)."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as error:
        raise GenomeError(
            f"{path}: cannot read the genome file ({error.strerror or error})"
        ) from error
    except UnicodeDecodeError as error:
        raise GenomeError(f"{path}: not a genome file: not a text file") from error
    try:
        if path.suffix == ".json":
            data: Any = json.loads(text)
        else:
            data = yaml.safe_load(text)
    except json.JSONDecodeError as error:
        raise GenomeError(
            f"{path}: not a genome file: not valid JSON (line {error.lineno}, "
            f"column {error.colno}: {error.msg})"
        ) from error
    except yaml.YAMLError as error:
        raise GenomeError(
            f"{path}: not a genome file: not valid YAML ({_yaml_problem(error)})"
        ) from error
    genes = data.get("genes") if isinstance(data, dict) else data
    if not isinstance(genes, list):
        raise GenomeError(f"{path}: not a genome file: it holds {_held(data)}; {EXPECTED}")
    try:
        array = np.asarray(genes, dtype=np.float64)
    except (ValueError, TypeError):
        raise GenomeError(
            f"{path}: not a genome file: the genes are not all numbers; {EXPECTED}"
        ) from None
    if array.ndim != 1:
        raise GenomeError(
            f"{path}: not a genome file: the genes are not a flat list of numbers; {EXPECTED}"
        )
    try:
        genome: npt.NDArray[np.float64] = validate_genomes(array)[0]
    except GenomeError as error:
        raise GenomeError(f"{path}: not a valid genome: {error}") from error
    return genome


def write_genome_file(path: Path, genome: npt.NDArray[np.float64], **metadata: Any) -> None:
    """Write one genome as JSON (`genes` plus any metadata), atomically."""
    atomic_write_text(
        Path(path), json.dumps({**metadata, "genes": [float(g) for g in genome]}, indent=1)
    )
