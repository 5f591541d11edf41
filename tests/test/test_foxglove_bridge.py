"""The live view with a real Foxglove client: the bridge executable beside a simulator and a
controller in their own processes, Foxglove's own WebSocket client (@foxglove/ws-protocol under
Node, tests/foxglove_client) subscribed to it; a lockstep episode's ir_scan, decoded from CDR
with the advertised ros2msg schema (@foxglove/rosmsg2-serialization), equals what rclpy received
and fb_sim's own IR sensor at the engine's poses; the arena, /tf and the path so far as the
bags hold them; `replay --live` serves a recorded bag to the same client; the bridge refuses a
taken or bad port in one line. Everything binds 127.0.0.1, on ports the system picks (0)."""

from __future__ import annotations

import json
import math
import os
import re
import shutil
import subprocess
import threading

import numpy as np
import pytest
import rclpy
from rclpy.serialization import deserialize_message
from sensor_msgs.msg import LaserScan

from fb_common.cli import DEBUG_VARIABLE
from fb_controller.genome import random_genomes
from fb_controller.rover import load_rover
from fb_evolution.nodes.bridge import SERVING, SUBSCRIBED
from fb_evolution.nodes.lockstep import LockstepDriver
from fb_evolution.recording import iter_bag_records, write_bag
from fb_sim.arena import load_arena
from fb_sim.engine import evaluate_genomes
from fb_sim.sensors import sense_ir
from fb_system_tests.processes import REPO_ROOT, ChildProcess, python_module, wait_for

CLIENT_DIR = REPO_ROOT / "tests" / "foxglove_client"
NODE = shutil.which("node")
TASK, STEPS = "T1", 30
DEADLINE = 120.0
"""Seconds before a wait gives up (against a hang; nothing here is timed)."""


def client_missing() -> str | None:
    if NODE is None:
        return "Node.js is not installed: the Foxglove client test needs node (Node 20) and npm"
    if not (CLIENT_DIR / "node_modules" / "@foxglove" / "ws-protocol").is_dir():
        return (
            "the npm packages of tests/foxglove_client are not installed (./run setup runs "
            "npm ci there when npm is on the PATH)"
        )
    return None


needs_client = pytest.mark.skipif(client_missing() is not None, reason=str(client_missing()))


class FoxgloveClient:
    """The Node client (tests/foxglove_client/client.mjs) subscribed to `topics` of `url`; its
    JSON lines collected as they come."""

    def __init__(self, url: str, *topics: str) -> None:
        self.popen = subprocess.Popen(
            [NODE, str(CLIENT_DIR / "client.mjs"), url, *topics],
            cwd=CLIENT_DIR,
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        self.events: list[dict] = []
        self.reader = threading.Thread(target=self._read, daemon=True)
        self.reader.start()

    def _read(self) -> None:
        for line in self.popen.stdout:
            self.events.append(json.loads(line))

    def messages(self, topic: str) -> list[dict]:
        return [e for e in list(self.events) if e["event"] == "message" and e["topic"] == topic]

    def wait(self, condition, what: str) -> None:
        def ready():
            if self.popen.poll() is not None:
                raise AssertionError(
                    f"the Foxglove client exited ({self.popen.returncode}): "
                    f"{self.events[-3:]} {self.popen.stderr.read()}"
                )
            return condition()

        wait_for(ready, DEADLINE, what)

    def close(self) -> int:
        """Close its input: it closes the connection and exits; returns its exit status."""
        if self.popen.poll() is None:
            self.popen.stdin.close()
            try:
                self.popen.wait(30.0)
            except subprocess.TimeoutExpired:
                self.popen.kill()
                self.popen.wait()
        self.reader.join(5.0)
        return self.popen.returncode


def serving_url(process: ChildProcess, what: str, prefix: str = SERVING) -> str:
    found = {}

    def served():
        if not process.alive():
            raise AssertionError(f"{what} exited: {process.output()}")
        match = re.search(re.escape(prefix) + r"(ws://127\.0\.0\.1:\d+)", process.output())
        found["url"] = match and match.group(1)
        return match is not None

    wait_for(served, DEADLINE, f"{what} to serve (log: {process.log_path})")
    return found["url"]


def subscriptions_logged(process: ChildProcess, topics) -> bool:
    output = process.output()
    return all(f"{SUBSCRIBED}{topic} " in output for topic in topics)


def as_float(value) -> float:
    return float(value)  # "Infinity", "NaN" as well as numbers


def stamp_ns(stamp: dict) -> int:
    return int(stamp["sec"]) * 1_000_000_000 + int(stamp["nanosec"])


@pytest.fixture(scope="module")
def graph(tmp_path_factory):
    """A simulator (lockstep), a controller and a bridge on a free port: (bridge, its URL)."""
    logs = tmp_path_factory.mktemp("live")
    sim = ChildProcess(
        python_module("fb_sim.nodes.sim", "--ros-args", "-p", f"task:={TASK}"),
        logs / "sim.log",
    )
    controller = ChildProcess(
        python_module("fb_controller.nodes.controller"), logs / "controller.log"
    )
    bridge = ChildProcess(
        python_module("fb_evolution.nodes.bridge", "--port", "0"), logs / "bridge.log"
    )
    try:
        yield bridge, serving_url(bridge, "the bridge")
    finally:
        codes = [process.stop() for process in (bridge, controller, sim)]
        assert codes == [0, 0, 0], (bridge.output(), controller.output(), sim.output())


@pytest.fixture(scope="module")
def genome():
    """A genome that lasts the whole test episode on the task, and the engine's poses (T, 3)."""
    arena = load_arena()
    genomes = random_genomes(200, np.random.default_rng(5))
    results = evaluate_genomes(arena, TASK, genomes, record_trajectories=True)
    index = int(np.flatnonzero(results.steps_survived >= STEPS)[0])
    return genomes[index], results.trajectories[index]


@pytest.fixture(scope="module")
def live_episode(graph, genome):
    """The episode driven in lockstep while the Foxglove client watches: (client events,
    what rclpy captured of the episode)."""
    bridge, url = graph
    topics = ("/ir_scan", "/light_scan", "/arena", "/tf", "/path", "/episode_state")
    rclpy.init()
    node = rclpy.create_node("live_view_test")
    driver = LockstepDriver(node)
    client = None
    try:
        # The simulator and the controller answer a probe step (a step's scans reach the
        # controller and its command the simulator; counting subscribers cannot tell, the
        # bridge subscribes too), before the client subscribes, so that it sees the episode
        # alone.
        driver.wait_for_publishers(TASK)
        rclpy.spin_once(node, timeout_sec=0.5)
        client = FoxgloveClient(url, *topics)
        # The bridge has the subscriptions before a message of the episode exists.
        wait_for(
            lambda: subscriptions_logged(bridge, topics),
            DEADLINE,
            f"the client's subscriptions in the bridge's log ({bridge.log_path})",
        )
        episode = driver.drive(genome[0], TASK, seed=3, steps=STEPS)
        last = {
            topic: max(m.log_time_ns for m in episode.messages if m.topic == topic)
            for topic in ("/odom", "/clock")
        }

        def everything_arrived():  # the topics' messages may interleave on their way
            paths, states = client.messages("/path"), client.messages("/episode_state")
            times = [int(e["timestamp"]) for e in list(client.events) if e["event"] == "time"]
            return (
                len(client.messages("/ir_scan")) >= STEPS
                and paths
                and states
                and times
                and stamp_ns(paths[-1]["message"]["header"]["stamp"]) == last["/odom"]
                and states[-1]["message"]["step"] == STEPS
                and times[-1] == last["/clock"]
            )

        client.wait(
            everything_arrived, "the episode's scans, its whole path, its last state and time"
        )
        assert client.close() == 0, client.popen.stderr.read()
        return client.events, episode
    finally:
        if client is not None:
            client.close()
        driver.destroy()
        node.destroy_node()
        rclpy.shutdown()


@needs_client
def test_the_client_decodes_ir_scan_as_rclpy_and_the_simulator_have_it(live_episode, genome):
    events, episode = live_episode
    info = next(e for e in events if e["event"] == "serverInfo")
    assert "time" in info["capabilities"]
    channel = next(e for e in events if e["event"] == "channel" and e["topic"] == "/ir_scan")
    assert (channel["schemaName"], channel["schemaEncoding"], channel["encoding"]) == (
        "sensor_msgs/msg/LaserScan",
        "ros2msg",
        "cdr",
    )
    received = [
        deserialize_message(m.data, LaserScan) for m in episode.messages if m.topic == "/ir_scan"
    ]
    decoded = [e for e in events if e["event"] == "message" and e["topic"] == "/ir_scan"]
    assert len(received) == STEPS and len(decoded) == STEPS
    arena = load_arena()
    trajectory = genome[1]
    expected_ir, expected_range = sense_ir(trajectory[:STEPS], arena.walls, load_rover())
    for k, (event, scan) in enumerate(zip(decoded, received, strict=True)):
        message = event["message"]
        ranges = np.array([as_float(v) for v in message["ranges"]], dtype=np.float32)
        intensities = np.array([as_float(v) for v in message["intensities"]], dtype=np.float32)
        # as rclpy received it, field by field
        np.testing.assert_array_equal(ranges, np.asarray(scan.ranges, dtype=np.float32))
        np.testing.assert_array_equal(intensities, np.asarray(scan.intensities, dtype=np.float32))
        assert stamp_ns(message["header"]["stamp"]) == (
            scan.header.stamp.sec * 1_000_000_000 + scan.header.stamp.nanosec
        )
        assert message["header"]["frame_id"] == scan.header.frame_id == "base_link"
        for field in (
            "angle_min",
            "angle_max",
            "angle_increment",
            "range_min",
            "range_max",
            "scan_time",
        ):
            assert np.float32(message[field]) == np.float32(getattr(scan, field)), field
        # as fb_sim's own sensor function has it at the engine's pose before step k
        np.testing.assert_array_equal(intensities, expected_ir[k])
        np.testing.assert_array_equal(ranges, expected_range[k].astype(np.float32))
        assert int(event["logTime"]) == stamp_ns(message["header"]["stamp"])
        assert event["unreadBytes"] == 0
    # the server's time follows /clock up to the episode's end
    times = [int(e["timestamp"]) for e in events if e["event"] == "time"]
    assert times == sorted(times)
    assert times[-1] == max(m.log_time_ns for m in episode.messages if m.topic == "/clock")


@needs_client
def test_the_client_sees_the_arena_the_transforms_and_the_path(live_episode, genome):
    events, episode = live_episode
    arena = load_arena()
    by_topic = {}
    for event in events:
        if event["event"] == "message":
            assert event["unreadBytes"] < 4, event["topic"]  # CDR's end padding at most
            by_topic.setdefault(event["topic"], []).append(event["message"])
    # the arena (latched: sent on subscribing, long after it was published)
    markers = by_topic["/arena"][-1]["markers"]
    walls = next(m for m in markers if m["ns"] == "walls")
    assert len(walls["points"]) == 2 * len(arena.walls)
    lights = [
        (m["pose"]["position"]["x"], m["pose"]["position"]["y"])
        for m in markers
        if m["ns"] == "lights"
    ]
    np.testing.assert_allclose(lights, arena.task(TASK).lights, atol=1e-12)
    # the path so far is the episode's odometry: the reset pose and one per step
    odometry = [m for m in episode.messages if m.topic == "/odom"]
    poses = episode.poses
    path = by_topic["/path"][-1]
    assert len(path["poses"]) == len(odometry) == STEPS + 1
    xy = [(p["pose"]["position"]["x"], p["pose"]["position"]["y"]) for p in path["poses"]]
    np.testing.assert_array_equal(xy, poses[:, :2])
    np.testing.assert_allclose(poses[:, :2], genome[1][: STEPS + 1, :2], rtol=0, atol=1e-9)
    assert path["header"]["frame_id"] == "odom"
    # /tf: odom -> base_link at every odometry message of the episode
    transforms = [t["transforms"][0] for t in by_topic["/tf"]]
    tail = transforms[-(STEPS + 1) :]
    assert {(t["header"]["frame_id"], t["child_frame_id"]) for t in tail} == {("odom", "base_link")}
    for transform, pose in zip(tail, poses, strict=True):
        translation, rotation = (
            transform["transform"]["translation"],
            transform["transform"]["rotation"],
        )
        assert (translation["x"], translation["y"]) == (pose[0], pose[1])
        yaw = 2.0 * math.atan2(rotation["z"], rotation["w"])  # a turn about z
        assert math.isclose(math.remainder(yaw - pose[2], 2 * math.pi), 0.0, abs_tol=1e-12)
    # the episode state, as the layout's plot and raw-message panels read it
    states = by_topic["/episode_state"]
    assert states[-1]["step"] == STEPS and states[-1]["task"] == TASK
    assert {"left_wheel_speed", "right_wheel_speed"} <= set(states[-1])
    assert {"f1_obstacle_avoidance", "f2_light_reaching"} <= set(states[-1]["result"])


@needs_client
def test_replay_live_serves_a_recorded_bag_to_the_client(live_episode, tmp_path):
    _, episode = live_episode
    bag = write_bag(tmp_path / f"{TASK}-EMO", episode.messages, episode.qos, {"task": TASK})
    recorded = [deserialize_message(r.data, LaserScan) for r in iter_bag_records(bag, ["/ir_scan"])]
    replay = ChildProcess(
        python_module(
            "fb_evolution.nodes.replay", str(bag), "--rate", "0", "--live", "--live-port", "0"
        ),
        tmp_path / "replay.log",
    )
    client = None
    try:
        url = serving_url(replay, "replay --live", prefix="replay: live view on ")
        # /ir_scan first: the replay plays once the first subscription is in (the others,
        # latched, are sent again on subscribing).
        client = FoxgloveClient(url, "/ir_scan", "/arena", "/path")
        client.wait(
            lambda: (
                len(client.messages("/ir_scan")) >= STEPS
                and any(len(m["message"]["poses"]) == STEPS + 1 for m in client.messages("/path"))
            ),
            "the bag's scans and its whole path",
        )
        wait_for(
            lambda: "live view stays up until Ctrl-C" in replay.output(),
            DEADLINE,
            "the replay to finish playing",
        )
        assert client.close() == 0
    finally:
        if client is not None:
            client.close()
        status = replay.stop()
    assert status == 0, replay.output()
    played = re.search(r"replay: played (\d+) messages", replay.output())
    assert played and int(played.group(1)) > len(episode.messages)  # with the bag's /path
    decoded = client.messages("/ir_scan")
    assert len(decoded) == len(recorded) == STEPS
    for event, scan in zip(decoded, recorded, strict=True):
        ranges = np.array([as_float(v) for v in event["message"]["ranges"]], dtype=np.float32)
        np.testing.assert_array_equal(ranges, np.asarray(scan.ranges, dtype=np.float32))
    assert client.messages("/arena")


def run_bridge(*args: str) -> subprocess.CompletedProcess:
    env = {key: value for key, value in os.environ.items() if key != DEBUG_VARIABLE}
    return subprocess.run(
        python_module("fb_evolution.nodes.bridge", *args),
        capture_output=True,
        text=True,
        timeout=DEADLINE,
        env=env,
        stdin=subprocess.DEVNULL,
    )


def test_the_bridge_refuses_a_taken_or_bad_port_in_one_line(graph):
    _, url = graph
    port = url.rsplit(":", 1)[1]
    taken = run_bridge("--port", port)
    assert taken.returncode == 1, taken
    assert taken.stderr.strip().splitlines() == [
        f"bridge: error: cannot serve the live view on 127.0.0.1:{port}: Failed to bind port: "
        "Address already in use (os error 98); the port is taken (another bridge or program "
        "serves on it): choose another with --port PORT, or --port 0 for any free one"
    ]
    bad = run_bridge("--ros-args", "-p", "port:=70000")
    assert bad.returncode == 2, bad
    assert bad.stderr.strip().splitlines() == [
        "bridge: error: parameter port:=70000 is out of range; allowed: an integer from 0 to 65535"
    ]
