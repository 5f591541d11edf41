"""The README cannot rot: every command README.md shows is found here and either run, in a short
form, through `./run` exactly as a user types it, or skipped for a stated reason.

Commands are read from README.md itself: every line of its code blocks and every inline code
span that starts like a command (`./run ...`, `ros2 ...`, `colcon ...`, `source ...`, `python3
-m pip ...`, optionally after VAR=value). Each must match one of RULES (first match wins), or the
test fails naming it: a new README command is either run or consciously skipped. Short forms:
`--help` for the long experiments, `--preset smoke` once (a module fixture shared by the
report, replay, library and controller commands), one generated trail instead of thirty, the
free-running simulator with the controller and the monitor for a few seconds (then SIGINT, a
clean exit), the replay as fast as possible, the bridge and `replay --live` on a free port until
SIGINT. Placeholders (RUN_DIR, FILE, F.yaml, lib.sqlite) become the fixtures' files.
"""

from __future__ import annotations

import os
import re
import shlex
import signal
import subprocess
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import pytest

from fb_evolution.nodes.bridge import SERVING
from fb_system_tests.processes import REPO_ROOT, wait_for

README = REPO_ROOT / "README.md"
RUN = REPO_ROOT / "run"
DEADLINE = 120.0
"""Seconds before a wait gives up (against a hang; nothing here is timed)."""
FREE_RUNNING = "mode:=free"
"""The README's free-running simulator: its sim command plus the inline `-p mode:=free ...`."""
INSTALLED = re.compile(r"install/(fb_\w+)/lib/\1/(\w+)")


# --- the README's commands ----------------------------------------------------------------------

COMMAND_START = re.compile(r"(?:[A-Z_]+=\S+ )*(?:\./run\b|ros2 |colcon |source |python3 -m pip )")


def readme_text() -> str:
    return README.read_text()


def readme_commands(text: str | None = None) -> list[str]:
    """Every command README.md shows, whitespace-normalised, in order, each once."""
    text = readme_text() if text is None else text
    found: list[str] = []
    fence = re.compile(r"^```[^\n]*\n(.*?)^```", re.S | re.M)
    for block in fence.findall(text):
        for line in re.sub(r"\\\n", " ", block).splitlines():
            line = re.sub(r"\s+#\s.*$", "", line.strip())
            if COMMAND_START.match(line):
                found.append(line)
    prose = fence.sub("", text)
    for span in re.findall(r"`([^`]+)`", prose):
        span = " ".join(span.split())
        if COMMAND_START.match(span):
            found.append(span)
    return list(dict.fromkeys(" ".join(c.split()) for c in found))


def free_running_parameters() -> list[str]:
    """The README's `-p mode:=free -p rate:=20` (the parameters it says make `sim` run by
    itself), as written there."""
    prose = re.sub(r"^```[^\n]*\n.*?^```", "", readme_text(), flags=re.S | re.M)
    spans = [s for s in re.findall(r"`([^`]+)`", prose) if FREE_RUNNING in s]
    assert spans, f"README.md no longer shows the free-running parameters ({FREE_RUNNING})"
    return shlex.split(spans[0])


# --- running them -------------------------------------------------------------------------------


def argv_of(command: str, **placeholders: str) -> tuple[dict[str, str], list[str]]:
    """(environment assignments, argv) of a README command, placeholders replaced, `./run` as
    the repository's run script."""
    words = shlex.split(command)
    env = {}
    while words and re.fullmatch(r"[A-Z_]+=\S*", words[0]):
        name, value = words.pop(0).split("=", 1)
        env[name] = value
    words = [placeholder(word, placeholders) for word in words]
    assert words[0] == "./run", command
    return env, [str(RUN), *words[1:]]


def placeholder(word: str, values: dict[str, str]) -> str:
    """`word` with each placeholder of `values` replaced (in one pass: a value is not
    searched again)."""
    if not values:
        return word
    names = "|".join(map(re.escape, sorted(values, key=len, reverse=True)))
    return re.sub(names, lambda found: values[found.group(0)], word)


def run(
    argv: list[str],
    env: dict[str, str] | None = None,
    stdin: str | None = None,
    timeout: float = 300,
) -> subprocess.CompletedProcess:
    return subprocess.run(
        argv,
        capture_output=True,
        text=True,
        timeout=timeout,
        input=stdin,
        env={**os.environ, **(env or {})},
        cwd=REPO_ROOT,
    )


class Running:
    """A README command started in the background, its output in a file."""

    def __init__(self, argv: list[str], log: Path, env: dict[str, str] | None = None) -> None:
        self.log = log
        self.handle = open(log, "w")  # closed by interrupt()
        self.popen = subprocess.Popen(
            argv,
            stdout=self.handle,
            stderr=subprocess.STDOUT,
            text=True,
            cwd=REPO_ROOT,
            env={**os.environ, **(env or {})},
        )

    def output(self) -> str:
        return self.log.read_text()

    def alive(self) -> bool:
        return self.popen.poll() is None

    def interrupt(self) -> int:
        """SIGINT (Ctrl-C), then its exit status (SIGKILL after DEADLINE: a hang fails)."""
        if self.alive():
            self.popen.send_signal(signal.SIGINT)
        try:
            status = self.popen.wait(DEADLINE)
        except subprocess.TimeoutExpired:
            self.popen.kill()
            self.popen.wait()
            raise AssertionError(
                f"{self.popen.args} did not exit on SIGINT: {self.output()}"
            ) from None
        finally:
            self.handle.close()
        return status


def canonical(command: str) -> str:
    """`./run install/PKG/lib/PKG/EXE ...` as `./run EXE ...` when the run script dispatches EXE
    to that path (checked by test_run_dispatches_the_readme_executables): one command, run
    once."""
    found = INSTALLED.search(command)
    if (
        found
        and found.group(2) in run_dispatch()
        and run_dispatch()[found.group(2)] == found.group(1)
    ):
        return command.replace(found.group(0), found.group(2), 1)
    return command


def run_dispatch() -> dict[str, str]:
    """EXE -> package of the run script's `EXE|...) exec "$ROOT/install/PKG/lib/PKG/$cmd"`."""
    table = {}
    pattern = r"^\s*([\w|]+)\) exec \"\$ROOT/install/(fb_\w+)/lib/\2/\$cmd\""
    for names, package in re.findall(pattern, RUN.read_text(), re.M):
        table.update(dict.fromkeys(names.split("|"), package))
    return table


# --- fixtures: one smoke run, one generated family ----------------------------------------------


@pytest.fixture(scope="module")
def smoke_run(tmp_path_factory):
    """`./run evolve --preset smoke` (the README's command) into a fresh directory."""
    commands = [c for c in readme_commands() if re.fullmatch(r"\./run evolve --preset smoke", c)]
    assert commands, "README.md no longer shows `./run evolve --preset smoke`"
    run_dir = tmp_path_factory.mktemp("readme") / "smoke"
    _, argv = argv_of(commands[0])
    done = run([*argv, "--output", str(run_dir), "--quiet"], timeout=600)
    return run_dir, done


@pytest.fixture(scope="module")
def run_dir(smoke_run):
    directory, done = smoke_run
    assert done.returncode == 0, done.stdout + done.stderr
    return directory


@pytest.fixture(scope="module")
def family(tmp_path_factory):
    """A one-trail family from `families generate` (the README's FILE and F.yaml)."""
    path = tmp_path_factory.mktemp("readme") / "family.yaml"
    done = run(
        [str(RUN), "families", "generate", "--trails", "1", "--seed", "1", "--output", str(path)]
    )
    assert done.returncode == 0, done.stderr
    return path


# --- the checks ---------------------------------------------------------------------------------

Check = Callable[[str, pytest.FixtureRequest, Path], None]


def check_help(command: str, request, tmp_path) -> None:
    """A long experiment (or a server): its `--help`, which must name the command's options."""
    env, argv = argv_of(command)
    program = argv[:2] if argv[1] != "dask" else argv[:3]
    done = run([*program, "--help"], env)
    assert done.returncode == 0, done.stderr
    assert "usage:" in done.stdout.lower(), done.stdout
    for option in re.findall(r"(?<!\S)--[a-z][\w-]*", command):
        assert option in done.stdout, f"{command}: {option} is not in its --help"
    for value in re.findall(r"--preset (\S+)", command):
        assert value in done.stdout, f"{command}: preset {value} is not in its --help"
    for word in re.findall(r"\b\w+(?=\|)|(?<=\|)\w+\b", command):  # `list|add|...`
        assert word in done.stdout, f"{command}: {word} is not in its --help"


def check_evolve_help(command: str, request, tmp_path) -> None:
    """`evolve --help`, and every option README.md lists for it is in the help."""
    env, argv = argv_of(command)
    done = run(argv, env)
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith("usage: evolve"), done.stdout
    listing = re.search(
        r"`\./run evolve --help` — every option:(.*?)\n(?:- |\n)", readme_text(), re.S
    )
    assert listing, "README.md no longer lists evolve's options after `./run evolve --help`"
    options = re.findall(r"`(--[a-z][\w-]*)", listing.group(1))
    assert len(options) >= 5, options
    for option in options:
        assert option in done.stdout, f"README lists {option}; evolve --help does not"


def check_smoke(command: str, request, tmp_path) -> None:
    directory, done = request.getfixturevalue("smoke_run")
    assert done.returncode == 0, done.stdout + done.stderr
    assert "evolve: done; Table 2 in" in done.stderr
    for name in (
        "table2.md",
        "figures/best_paths.png",
        "bags/T1-EMO/metadata.yaml",
        "best/T1-EMO.json",
    ):
        assert (directory / name).is_file(), name


def check_setup(command: str, request, tmp_path) -> None:
    env, argv = argv_of(command)
    done = run(argv, env)
    assert done.returncode == 0 and "set-up complete" in done.stdout, done.stdout + done.stderr


def check_shell(command: str, request, tmp_path) -> None:
    """The interactive shell, fed two lines: it is the environment's (the venv, the workspace)."""
    env, argv = argv_of(command)
    done = run(
        argv, env, stdin='echo "VENV=$VIRTUAL_ENV PREFIX=$AMENT_PREFIX_PATH"\nexit\n', timeout=60
    )
    assert done.returncode == 0, done.stderr
    assert f"VENV={REPO_ROOT / '.venv'}" in done.stdout, done.stdout
    assert str(REPO_ROOT / "install" / "fb_evolution") in done.stdout, done.stdout


def check_families_generate(command: str, request, tmp_path) -> None:
    """One trail instead of thirty (the same code path, seconds)."""
    out = tmp_path / "F.yaml"
    env, argv = argv_of(command, FILE=str(out), **{"F.yaml": str(out)})
    argv = [
        ("1" if prev == "--trails" else word)
        for prev, word in zip(["", *argv[:-1]], argv, strict=True)
    ]
    done = run(argv, env)
    assert done.returncode == 0, done.stderr
    assert f"wrote {out}: 1 trails" in done.stdout and out.is_file(), done.stdout


def check_families_check(command: str, request, tmp_path) -> None:
    env, argv = argv_of(command, FILE=str(request.getfixturevalue("family")))
    done = run(argv, env)
    assert done.returncode == 0, done.stdout + done.stderr
    assert "PASS: all 1 trails" in done.stdout, done.stdout


def check_acceptance(command: str, request, tmp_path) -> None:
    values = {"F.yaml": str(request.getfixturevalue("family"))} if "F.yaml" in command else {}
    env, argv = argv_of(command, **values)
    done = run(argv, env)
    assert done.returncode == 0, done.stdout + done.stderr
    assert re.search(r"^PASS: all \d+ trails pass all 3 checks", done.stdout, re.M), done.stdout


def check_report(command: str, request, tmp_path) -> None:
    directory = request.getfixturevalue("run_dir")
    (directory / "table2.csv").unlink()
    env, argv = argv_of(command, RUN_DIR=str(directory))
    done = run(argv, env)
    assert done.returncode == 0, done.stderr
    assert "report: wrote table2.md, table2.csv" in done.stdout, done.stdout
    assert (directory / "table2.csv").is_file()


def check_verify(command: str, request, tmp_path) -> None:
    """On the smoke run: every group it names (default: every target group; with --source the
    source groups too) reproduced bit for bit, and nothing differs."""
    directory = request.getfixturevalue("run_dir")
    env, argv = argv_of(command, RUN_DIR=str(directory))
    done = run([*argv, "--quiet"], env)
    assert done.returncode == 0, done.stdout + done.stderr
    named = [w for w in argv[2:] if w.startswith(("source-", "target-"))]
    expected = named or [f"target-T{i}-{a}" for i in range(1, 7) for a in ("EMO", "ESO", "random")]
    if "--source" in argv:
        expected += ["source-ESO", "source-EMO"]
    for group in expected:
        assert f"{group}: reproduced bit for bit" in done.stdout, done.stdout
    assert re.search(r"^verify: nothing differs \(\d+ checked\)$", done.stdout, re.M)


def check_library_list(command: str, request, tmp_path) -> None:
    directory = request.getfixturevalue("run_dir")
    database = tmp_path / "lib.sqlite"
    added = run([str(RUN), "library", "add", str(database), str(directory)])
    assert added.returncode == 0, added.stderr
    env, argv = argv_of(command, **{"lib.sqlite": str(database)})
    done = run(argv, env)
    assert done.returncode == 0, done.stderr
    assert "/EMO/seed" in done.stdout and "/ESO/seed" in done.stdout, done.stdout


def check_replay(command: str, request, tmp_path) -> None:
    """As fast as possible (`--rate 0`): a smoke bag lasts 1000 s of simulated time."""
    directory = request.getfixturevalue("run_dir")
    env, argv = argv_of(command, RUN_DIR=str(directory))
    argv = [
        ("0" if prev == "--rate" else word)
        for prev, word in zip(["", *argv[:-1]], argv, strict=True)
    ]
    done = run(argv, env)
    assert done.returncode == 0, done.stderr
    assert re.search(r"^replay: played [1-9]\d* messages$", done.stdout, re.M), done.stdout


def check_replay_live(command: str, request, tmp_path) -> None:
    """On a free port: it announces the live view and waits for a Foxglove client; Ctrl-C ends
    it cleanly."""
    directory = request.getfixturevalue("run_dir")
    env, argv = argv_of(command, RUN_DIR=str(directory))
    replay = Running([*argv, "--live-port", "0"], tmp_path / "replay.log", env)
    try:
        wait_for(
            lambda: "waiting for a Foxglove client" in replay.output() or not replay.alive(),
            DEADLINE,
            "replay --live to serve",
        )
        assert re.search(r"replay: live view on ws://127\.0\.0\.1:\d+", replay.output()), (
            replay.output()
        )
    finally:
        status = replay.interrupt()
    assert status == 0, replay.output()
    assert "replay: interrupted" in replay.output()
    assert "Traceback" not in replay.output()


def check_bridge(command: str, request, tmp_path) -> None:
    """On a free port (`--port 0`) for as long as it takes to serve, then Ctrl-C."""
    env, argv = argv_of(command)
    bridge = Running([*argv[:2], "--port", "0", *argv[2:]], tmp_path / "bridge.log", env)
    try:
        wait_for(
            lambda: SERVING in bridge.output() or not bridge.alive(),
            DEADLINE,
            "the bridge to serve",
        )
        assert re.search(re.escape(SERVING) + r"ws://127\.0\.0\.1:\d+", bridge.output()), (
            bridge.output()
        )
    finally:
        status = bridge.interrupt()
    assert status == 0, bridge.output()
    assert "Traceback" not in bridge.output()


def check_evolve_live(command: str, request, tmp_path) -> None:
    """`evolve --live` in short: the smoke preset on T1 alone, the bridge on a free port; its URL
    is printed, the run ends cleanly and the bridge with it (its log: served, then stopped)."""
    env, argv = argv_of(command)
    run_dir = tmp_path / "live"
    done = run(
        [
            *argv,
            "--preset",
            "smoke",
            "--set",
            "target.tasks=[T1]",
            "--live-port",
            "0",
            "--quiet",
            "--output",
            str(run_dir),
        ],
        env,
        timeout=600,
    )
    assert done.returncode == 0, done.stderr
    found = re.search(
        r"^evolve: live view on (ws://127\.0\.0\.1:\d+): in Foxglove", done.stderr, re.M
    )
    assert found, done.stderr
    assert "evolve: done; Table 2 in" in done.stderr
    log = (run_dir / "logs" / "bridge.log").read_text()
    assert f"{SERVING}{found.group(1)}" in log and "Traceback" not in log, log
    assert (run_dir / "bags" / "T1-EMO" / "metadata.yaml").is_file()


@pytest.fixture(scope="module")
def free_running(run_dir, tmp_path_factory):
    """The README's sim (with `-p mode:=free -p rate:=20`), controller (the smoke run's T1-EMO
    genome) and monitor, together until the monitor shows the rover moving; then Ctrl-C to each.
    {README command: (exit status, output)}."""
    commands = {}
    for command in readme_commands():
        found = re.match(
            r"\./run (?:install/fb_\w+/lib/fb_\w+/)?(sim|controller|monitor)\b", command
        )
        if found and "__ns:=" not in command:
            commands.setdefault(found.group(1), command)
    assert set(commands) == {"sim", "controller", "monitor"}, commands
    logs = tmp_path_factory.mktemp("free")
    started = {}
    try:
        for name in ("sim", "controller", "monitor"):
            env, argv = argv_of(commands[name], RUN_DIR=str(run_dir))
            if name == "sim":
                argv += free_running_parameters()
            started[name] = Running(argv, logs / f"{name}.log", env)
        monitor = started["monitor"]
        # a frame with the simulator's scans and odometry and the controller's commands
        wait_for(
            lambda: (
                showing_the_graph(monitor.output()) or not all(p.alive() for p in started.values())
            ),
            DEADLINE,
            "the monitor to show the simulator's and the controller's topics",
        )
    finally:
        results = {}
        for name in ("monitor", "controller", "sim"):
            if name in started:
                status = started[name].interrupt()
                results[canonical(commands[name])] = (status, started[name].output())
    return results


LIVE_TOPICS = ("/ir_scan", "/light_scan", "/odom", "/cmd_vel", "/clock")


def showing_the_graph(output: str) -> bool:
    """Whether the monitor's last frame has a rate for each of LIVE_TOPICS."""
    frame = output.rsplit("fb monitor", 1)[-1]
    return all(re.search(re.escape(t) + r"\s+[\d.]+ Hz", frame) for t in LIVE_TOPICS)


def check_free_running(command: str, request, tmp_path) -> None:
    results = request.getfixturevalue("free_running")
    status, output = results[command]
    assert status == 0, output
    assert "Traceback" not in output and "error" not in output.lower(), output
    if "monitor" in command:
        assert showing_the_graph(output), output


@dataclass(frozen=True)
class Rule:
    pattern: str
    """A regular expression the whole (normalised) command must match."""
    check: Check | None = None
    skip: str | None = None
    """Why the command is not run (exactly one of check and skip)."""


ROS = "needs a full ROS 2 install (ros2, colcon, /opt/ros): the pip set-up has none"
RULES = [
    Rule(r"(?:ros2|colcon|source|python3 -m pip) .*", skip=ROS),
    Rule(
        r"ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET \./run .*",
        skip="needs other hosts (discovery across the subnet); test_workers runs external "
        "workers on this host",
    ),
    Rule(
        r"\./run (?:evolve|study) .*--scheduler tcp://SCHEDULER_HOST:\d+.*",
        skip="needs a Dask cluster on other hosts; test_dask runs evolve and study on a local one",
    ),
    Rule(r"\./run test\b.*", skip="the whole suite, which this test is part of"),
    Rule(
        r"\./run (?:python benchmarks/\w+\.py|bash benchmarks/\w+\.sh).*",
        skip="a benchmark: minutes of measuring, figures and no assertions (README: "
        "Benchmarks); the suite has the reduced ZDT comparison",
    ),
    Rule(
        r"FB_DEBUG=1 \./run \.\.\.",
        skip="a pattern (any command with FB_DEBUG=1), not a command; test_parameters checks "
        "the traceback it asks for",
    ),
    Rule(r"\./run evolve --help", check_evolve_help),
    Rule(r"\./run evolve --preset smoke", check_smoke),
    Rule(r"\./run evolve --live(?: --live-port \d+)?", check_evolve_live),
    Rule(r"\./run (?:evolve|study)(?: --preset [\w-]+)?", check_help),
    Rule(r"\./run evolve --resume RUN_DIR", check_help),
    Rule(r"\./run dask (?:scheduler|worker) .*", check_help),
    Rule(r"\./run library (?:\w+\|)+\w+ .*", check_help),
    Rule(r"\./run library list \S+", check_library_list),
    Rule(r"\./run setup", check_setup),
    Rule(r"\./run shell", check_shell),
    Rule(r"\./run families generate .*", check_families_generate),
    Rule(r"\./run families check FILE", check_families_check),
    Rule(r"\./run acceptance(?: --arena F\.yaml)?", check_acceptance),
    Rule(r"\./run report RUN_DIR", check_report),
    Rule(r"\./run verify(?: --source)? RUN_DIR(?: (?:source|target)-[\w-]+)*", check_verify),
    Rule(r"\./run replay RUN_DIR/bags/[\w-]+ --rate \d+(?:\.\d*)? --live", check_replay_live),
    Rule(r"\./run replay RUN_DIR/bags/[\w-]+(?: --rate \d+(?:\.\d*)?)?", check_replay),
    Rule(r"\./run bridge(?: --ros-args .*)?", check_bridge),
    Rule(
        r"\./run (?:install/fb_\w+/lib/fb_\w+/)?(?:sim|controller|monitor)(?: --ros-args .*)?",
        check_free_running,
    ),
]


def rule_for(command: str) -> Rule:
    for rule in RULES:
        if re.fullmatch(rule.pattern, canonical(command)):
            return rule
    pytest.fail(
        f"README.md shows `{command}`, which no rule of {__name__}.RULES matches: add "
        "a rule that runs it in a short form, or one that skips it with the reason"
    )


# --- the tests ----------------------------------------------------------------------------------


def test_the_readme_shows_commands_of_every_kind():
    commands = readme_commands()
    assert len(commands) >= 30, commands
    for expected in ("./run evolve --preset smoke", "./run bridge", "./run study"):
        assert expected in commands, f"{expected} not found in README.md: {commands}"


def test_run_dispatches_the_readme_executables():
    """`./run EXE` is the installed EXE for the executables the README shows by both names."""
    table = run_dispatch()
    for name, package in (
        ("evolve", "fb_evolution"),
        ("report", "fb_evolution"),
        ("families", "fb_sim"),
        ("acceptance", "fb_sim"),
        ("sim", "fb_sim"),
        ("monitor", "fb_sim"),
        ("controller", "fb_controller"),
    ):
        assert table.get(name) == package, table


def test_every_rule_matches_a_readme_command():
    """A rule whose command left the README goes too (no silent, stale coverage)."""
    used = {rule_for(command).pattern for command in readme_commands()}
    assert [r.pattern for r in RULES if r.pattern not in used] == []


@pytest.mark.parametrize("command", list(dict.fromkeys(map(canonical, readme_commands()))), ids=str)
def test_readme_command(command, request, tmp_path):
    """Each README command once (`./run install/PKG/lib/PKG/EXE` and `./run EXE` are one)."""
    rule = rule_for(command)
    if rule.skip is not None:
        pytest.skip(f"{command}: {rule.skip}")
    rule.check(command, request, tmp_path)
