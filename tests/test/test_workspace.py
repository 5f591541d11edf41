"""The workspace: fb_msgs builds and imports, its services work across processes over DDS, and
the wheels' CMake exports were repaired (a clean build of fb_msgs succeeds)."""

import os
import subprocess
import sys
from pathlib import Path

import rclpy

from fb_system_tests.processes import REPO_ROOT, ChildProcess, python_module, wait_for

FOREIGN_PREFIX = "/opt/python/cp311-cp311"


def test_interfaces_import_with_documented_fields():
    from fb_msgs.msg import EpisodeResult, EpisodeState, GenerationStats, Genome
    from fb_msgs.srv import EvaluateBatch, LoadGenome, ResetEpisode, StepSimulation

    assert Genome(genes=[0.5] * 55).genes.tolist() == [0.5] * 55
    result = EpisodeResult(f1_obstacle_avoidance=0.25, target_time=1.0, crashed=True)
    state = EpisodeState(task="T1", step=3, result=result)
    assert state.result.crashed and state.result.f1_obstacle_avoidance == 0.25
    assert GenerationStats(objective_names=["f2_light_reaching"]).objective_names == [
        "f2_light_reaching"
    ]
    for service in (EvaluateBatch, LoadGenome, ResetEpisode, StepSimulation):
        response = service.Response()
        assert response.success is False and response.message == ""
    request = EvaluateBatch.Request(task="T1", genome_length=55, genomes=[0.0] * 110)
    assert len(request.genomes) == 110


def test_service_between_two_processes_over_dds(tmp_path):
    from fb_msgs.msg import Genome
    from fb_msgs.srv import LoadGenome

    server = ChildProcess(
        python_module("fb_system_tests.genome_echo_server"), tmp_path / "server.log"
    )
    rclpy.init()
    node = rclpy.create_node("workspace_test_client")
    try:
        client = node.create_client(LoadGenome, "load_genome")
        wait_for(
            lambda: client.wait_for_service(timeout_sec=0.1),
            20.0,
            f"the echo server's service (log: {server.output()})",
        )
        genes = [0.1 * i for i in range(55)]
        future = client.call_async(LoadGenome.Request(genome=Genome(genes=genes)))
        rclpy.spin_until_future_complete(node, future, timeout_sec=10.0)
        response = future.result()
        assert response is not None, "no response within 10 s"
        assert response.success is True
        assert response.message == f"length=55 sum={sum(genes):.6f}"
        future = client.call_async(LoadGenome.Request(genome=Genome(genes=[float("nan")])))
        rclpy.spin_until_future_complete(node, future, timeout_sec=10.0)
        assert future.result().success is False
    finally:
        node.destroy_node()
        rclpy.shutdown()
        assert server.stop() == 0, server.output()


def _venv() -> Path:
    return Path(os.environ.get("VIRTUAL_ENV", sys.prefix))


def test_cmake_exports_name_no_build_machine_paths():
    offenders = []
    for path in (_venv() / "share").rglob("*.cmake"):
        if FOREIGN_PREFIX in path.read_text(errors="ignore"):
            offenders.append(str(path))
    assert offenders == [], f"unrepaired CMake exports: {offenders[:5]}"


def test_fb_msgs_builds_from_a_clean_build_directory(tmp_path):
    """Fails without the CMake repair: rosidl's Python generator would look for the build
    machine's Python headers."""
    build = subprocess.run(
        [
            "colcon",
            "--log-base",
            str(tmp_path / "log"),
            "build",
            "--packages-select",
            "fb_msgs",
            "--base-paths",
            str(REPO_ROOT / "src" / "fb_msgs"),
            "--build-base",
            str(tmp_path / "build"),
            "--install-base",
            str(tmp_path / "install"),
            "--event-handlers",
            "console_cohesion+",
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert build.returncode == 0, build.stdout[-3000:] + build.stderr[-3000:]
    site = next((tmp_path / "install").glob("fb_msgs/lib/python3*/site-packages"))
    probe = subprocess.run(
        [
            sys.executable,
            "-c",
            "import fb_msgs.srv, fb_msgs.msg; print(fb_msgs.msg.__file__); "
            "print(fb_msgs.srv.EvaluateBatch.Request(genome_length=55).genome_length)",
        ],
        capture_output=True,
        text=True,
        env={**os.environ, "PYTHONPATH": str(site)},
        timeout=60,
    )
    assert probe.returncode == 0, probe.stderr
    module_file, length = probe.stdout.split()
    assert module_file.startswith(str(tmp_path)) and length == "55"


def run_script(*args: str) -> subprocess.CompletedProcess:
    """./run as the user types it, from the repository's root."""
    return subprocess.run(
        ["./run", *args], cwd=REPO_ROOT, capture_output=True, text=True, timeout=600
    )


def test_run_names_an_unknown_command_and_lists_its_commands():
    done = run_script("evlove")
    assert done.returncode == 2, done
    first, *rest = done.stderr.splitlines()
    assert first.startswith("fb: unknown command 'evlove'"), done.stderr
    listed = "\n".join(rest)
    for command in ("./run evolve", "./run study", "./run test", "./run shell", "./run CMD"):
        assert command in listed, listed
    # a program of the environment still runs, its status kept; ./run is how the user typed it
    done = run_script("python", "-c", "import os, sys; print(os.environ['FB_RUN']); sys.exit(3)")
    assert done.returncode == 3 and done.stdout == "./run\n", done
