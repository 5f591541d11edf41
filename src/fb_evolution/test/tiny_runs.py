"""The tiny experiment every in-process pipeline test runs (a few seconds), as --set overrides."""

TINY = [
    "source.runs=2",
    "source.population=8",
    "source.generations=3",
    "source.ancestors=6",
    "target.runs=2",
    "target.population=8",
    "target.generations=3",
    "target.tasks=[T1, T5]",
]
"""Two source runs of 8 genomes for 3 generations, 6 ancestors; two target runs of 8 for 3
generations on T1 and T5."""
