"""Genome files: what `evolve` writes for the best controllers and the controller node reads.

A genome file is JSON or YAML holding either a list of genes or a mapping with a `genes` list
(other keys, e.g. task, seed, fitness, are kept for the reader but ignored here).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from fb_controller.genome import GenomeError, validate_genomes


def load_genome_file(path: Path) -> np.ndarray:
    """Read and validate one genome, (55,) float64; GenomeError names the file on failure."""
    try:
        text = Path(path).read_text()
    except OSError as error:
        raise GenomeError(f"{path}: cannot read the genome file: {error}") from error
    try:
        data: Any = json.loads(text) if Path(path).suffix == ".json" else yaml.safe_load(text)
    except (json.JSONDecodeError, yaml.YAMLError) as error:
        raise GenomeError(f"{path}: not valid JSON/YAML: {error}") from error
    genes = data.get("genes") if isinstance(data, dict) else data
    if not isinstance(genes, list):
        raise GenomeError(f"{path}: expected a list of genes or a mapping with a 'genes' list")
    try:
        return validate_genomes(np.asarray(genes, dtype=np.float64))[0]
    except (GenomeError, ValueError, TypeError) as error:
        raise GenomeError(f"{path}: {error}") from error


def write_genome_file(path: Path, genome: np.ndarray, **metadata: Any) -> None:
    """Write one genome as JSON (`genes` plus any metadata), atomically."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(path.suffix + ".tmp")
    tmp.write_text(json.dumps({**metadata, "genes": [float(g) for g in genome]}, indent=1))
    tmp.replace(path)
