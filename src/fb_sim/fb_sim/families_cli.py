"""`families`: the task-family generator (fb_sim.families) from the command line.

`families generate --trails 30 --seed 1 --output FILE` writes the family; the file is an arena
file (load_arena, `evolve --set arena_file=FILE`, `acceptance --arena FILE`) with a top-level
`generator` mapping recording the seed, the settings and every verdict. `families check FILE`
re-verifies it (fb_sim.family_file).
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import yaml

from fb_common.cli import (
    RUNTIME_ERROR,
    USAGE_ERROR,
    OneLineParser,
    one_line,
    positive_int,
    report_error,
    seed_value,
)
from fb_common.config import ConfigError
from fb_controller.rover import load_rover
from fb_sim.arena import load_arena
from fb_sim.families import (
    SETTING_NAMES,
    GenerationError,
    generate_family,
    generate_source_layout,
    load_generator_settings,
)
from fb_sim.family_file import check_family_file, write_family

EPILOG = """\
examples:
  families generate --trails 30 --seed 1 --output family-seed1.yaml
  families generate --trails 6 --seed 7 --output f.yaml --set genomes=2000 --set min_route_m=1.0
  families generate --trails 10 --seed 2 --output f.yaml --source-lights 13  # generated source
  families check family-seed1.yaml
  acceptance --arena family-seed1.yaml     # the family file is an arena file: so do
  evolve --set arena_file=$PWD/family-seed1.yaml --set 'target.tasks=[G01, G02, G03]'
  sim --ros-args -p arena_file:=$PWD/family-seed1.yaml -p task:=G01

exit status: 0 done / every trail passes; 1 gave up after max_attempts / a trail fails;
2 bad usage or input; 130 interrupted (nothing written)
"""


def build_parser() -> argparse.ArgumentParser:
    parser = OneLineParser(
        prog="families",
        description="Generate task families (target trails that meet the structural "
        "constraints and pass\nthe acceptance test) as arena files, and re-check them. "
        "`families COMMAND --help` for each.",
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    commands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    gen = commands.add_parser(
        "generate",
        help="sample trails and write a family file",
        description="Sample target trails under the constraints, keep those passing the "
        "acceptance test, and write\nthe family (an arena file) with its seed and settings; "
        "the same seed gives the same file.\nProgress: one line per accepted trail on stderr.",
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    gen.add_argument("--trails", type=positive_int, required=True, help="trails to generate")
    gen.add_argument("--seed", type=seed_value, default=1, help="generator seed (default 1)")
    gen.add_argument("--output", required=True, metavar="FILE", help="family file to write")
    gen.add_argument("--force", action="store_true", help="overwrite FILE if it exists")
    gen.add_argument(
        "--arena",
        default=None,
        metavar="BASE",
        help="base arena file: walls, start, episode, source task (default: the shipped one)",
    )
    gen.add_argument(
        "--settings",
        default=None,
        metavar="YAML",
        help="generator settings file, any subset of the keys of the shipped "
        "fb_sim/config/family_generator.yaml",
    )
    gen.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        dest="assignments",
        help=f"override one setting (repeatable); keys: {', '.join(SETTING_NAMES)}",
    )
    gen.add_argument(
        "--source-layout",
        choices=("arena", "generated"),
        default=None,
        help="source task: the base arena's (default) or a generated greedy cover of free space",
    )
    gen.add_argument(
        "--source-lights",
        type=positive_int,
        default=None,
        metavar="N",
        help="with a generated source layout: exactly N lights (default: as many as covering "
        "free space takes)",
    )
    gen.add_argument("--quiet", action="store_true", help="no progress lines")
    chk = commands.add_parser(
        "check",
        help="re-verify every trail of a family file",
        description="Re-verify every target trail of a family file against the structural "
        "constraints and the\nacceptance test, with the settings and seed the file records "
        "(the same random genomes).\nOne line per trail; exit 0 when all pass, 1 otherwise, "
        "2 for a file that is not a family.",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    chk.add_argument("file", metavar="FILE", help="family file written by `families generate`")
    chk.add_argument(
        "--genomes",
        type=positive_int,
        default=None,
        help="random genomes per trail (default: the recorded setting)",
    )
    return parser


def _assignments(texts: Sequence[str]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for text in texts:
        key, sep, value = text.partition("=")
        if not sep or not key.strip():
            raise ValueError(f"--set takes key=value (e.g. genomes=2000), got {text!r}")
        try:
            out[key.strip()] = yaml.safe_load(value) if value.strip() else None
        except yaml.YAMLError as error:
            problem = getattr(error, "problem", None) or error
            raise ValueError(
                f"--set {key.strip()}: {value!r} is not a valid YAML value "
                f"({one_line(str(problem))})"
            ) from error
    return out


def _error(error: BaseException | str) -> int:
    """Bad usage or input: one line, exit 2 (FB_DEBUG=1: an exception's traceback)."""
    return report_error("families", error, USAGE_ERROR)


def _generate(args: argparse.Namespace) -> int:
    output = Path(args.output)
    if output.is_dir():
        return _error(f"{output} is a directory; --output names the family file to write")
    if output.exists() and not args.force:
        return _error(f"{output} exists; refusing to overwrite it (use --force)")
    if not output.parent.is_dir():
        return _error(f"the directory of {output} does not exist")
    layout = args.source_layout or ("generated" if args.source_lights is not None else "arena")
    if layout == "arena" and args.source_lights is not None:
        return _error("--source-lights needs --source-layout generated")
    try:
        rover = load_rover()
        arena = load_arena(args.arena, rover)
        settings = load_generator_settings(
            None if args.settings is None else Path(args.settings), _assignments(args.assignments)
        )
        source = None
        if layout == "generated":
            source = generate_source_layout(arena, args.seed, settings, rover, args.source_lights)
    except (ConfigError, ValueError) as error:
        return _error(error)
    except KeyboardInterrupt:
        print("families: interrupted; nothing written", file=sys.stderr)
        return 130
    accepted = [0]

    def progress(line: str) -> None:
        accepted[0] += 1
        if not args.quiet:
            print(f"families: {line}", file=sys.stderr, flush=True)

    try:
        family = generate_family(arena, args.trails, args.seed, settings, source, rover, progress)
        if output.exists() and not args.force:
            return _error(f"{output} appeared while generating; refusing to overwrite it")
        write_family(output, family)
    except KeyboardInterrupt:
        print(
            f"families: interrupted after {accepted[0]} accepted trails; nothing written",
            file=sys.stderr,
        )
        return 130
    except GenerationError as error:
        return report_error("families", error, RUNTIME_ERROR)
    except ValueError as error:
        return _error(error)
    print(
        f"wrote {output}: {len(family.trails)} trails, {family.attempts} attempts "
        f"({family.attempts / len(family.trails):.1f} per trail), seed {family.seed}, "
        f"{family.seconds:.1f} s"
    )
    return 0


def _check(args: argparse.Namespace) -> int:
    try:
        arena, settings, results = check_family_file(Path(args.file), args.genomes)
    except (ConfigError, ValueError) as error:
        return _error(error)
    print(
        f"family {arena.name} ({arena.source_file}, sha256 {arena.sha256}): {len(results)} "
        f"trails, {settings.genomes} genomes each, threshold {settings.threshold:g}"
    )
    for result in results:
        print(result.line())
    failed = [r.name for r in results if not r.passed]
    if failed:
        print(f"FAIL: {len(failed)} of {len(results)} trails fail: {', '.join(failed)}")
        return 1
    print(f"PASS: all {len(results)} trails")
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """Command line `families generate ...` / `families check FILE`; returns the exit status."""
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as stop:  # --help (0) or bad usage (2, message printed by argparse)
        return int(stop.code or 0)
    if args.command == "generate":
        return _generate(args)
    return _check(args)


if __name__ == "__main__":
    raise SystemExit(main())
