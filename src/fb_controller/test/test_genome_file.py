"""Genome files: a written genome reads back bit for bit, and every file that is not a genome is
refused with one line naming the file and what is wrong with it."""

import json

import numpy as np
import pytest

from fb_controller.genome import GENOME_LENGTH, GenomeError, random_genomes
from fb_controller.genome_file import load_genome_file, write_genome_file

MARKDOWN = "# fb\n\n```bash\n./run evolve\n```\n"


def test_a_written_genome_reads_back_exactly(tmp_path):
    genome = random_genomes(1, np.random.default_rng(5))[0]
    path = tmp_path / "best" / "T1-EMO.json"
    write_genome_file(path, genome, task="T1", fitness=0.25)
    assert json.loads(path.read_text())["task"] == "T1"
    np.testing.assert_array_equal(load_genome_file(path), genome)
    assert sorted(p.name for p in path.parent.iterdir()) == ["T1-EMO.json"]


def test_yaml_lists_and_mappings_are_genomes(tmp_path):
    genes = [0.5] * GENOME_LENGTH
    listed = tmp_path / "g.yaml"
    listed.write_text("\n".join(f"- {g}" for g in genes))
    mapped = tmp_path / "g2.yml"
    mapped.write_text(f"task: T2\ngenes: {genes}\n")
    for path in (listed, mapped):
        np.testing.assert_array_equal(load_genome_file(path), genes)


@pytest.mark.parametrize(
    ("name", "content", "problem"),
    [
        (
            "README.md",
            MARKDOWN,
            "not a genome file: not valid YAML (line 3, column 1: found character '`' that cannot "
            "start any token)",
        ),
        (
            "g.json",
            '{"genes": [1, 2,',
            "not a genome file: not valid JSON (line 1, column 17: Expecting value)",
        ),
        (
            "notes.txt",
            "just some words",
            "not a genome file: it holds a text; expected a list of "
            "55 genes or a mapping with a 'genes' list",
        ),
        (
            "g.yaml",
            "task: T1\nseed: 3\n",
            "not a genome file: it holds a mapping without a 'genes' list; expected",
        ),
        ("empty.yaml", "", "not a genome file: it holds nothing"),
        (
            "g.json",
            json.dumps({"genes": ["a"] * 55}),
            "not a genome file: the genes are not all numbers",
        ),
        (
            "g.json",
            json.dumps([[0.0] * 55, [0.0] * 55]),
            "not a genome file: the genes are not a flat list",
        ),
        (
            "g.json",
            json.dumps([0.0] * 54),
            "not a valid genome: each genome must have 55 genes, got 54",
        ),
        (
            "g.json",
            json.dumps([0.0] * 54 + [float("nan")]),
            "not a valid genome: genome 0 gene 54 is not finite",
        ),
    ],
)
def test_a_file_that_is_not_a_genome_is_one_line_naming_it(tmp_path, name, content, problem):
    path = tmp_path / name
    path.write_text(content)
    with pytest.raises(GenomeError) as caught:
        load_genome_file(path)
    message = str(caught.value)
    assert "\n" not in message
    assert message.startswith(f"{path}: {problem}")


def test_a_missing_directory_or_binary_file_is_one_line(tmp_path):
    binary = tmp_path / "g.yaml"
    binary.write_bytes(b"\xff\xfe\x00\x81" * 10)
    for path, problem in (
        (tmp_path / "none.json", "cannot read the genome file (No such file"),
        (tmp_path, "cannot read the genome file (Is a directory)"),
        (binary, "not a genome file: not a text file"),
    ):
        with pytest.raises(GenomeError) as caught:
            load_genome_file(path)
        assert str(caught.value).startswith(f"{path}: {problem}")
