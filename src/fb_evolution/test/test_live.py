"""The live view's feed gives Foxglove what a recorded bag holds (the same bytes, /tf and /path
derived the same way), its path restarts with each episode whatever order the topics arrive in,
latched topics are kept for late subscribers; the server starts on a free port and refuses a
taken one; the shipped layout names only topics and fields the bridge and the bags have."""

import json

import pytest
from geometry_msgs.msg import Twist
from nav_msgs.msg import Odometry
from rclpy.serialization import deserialize_message, serialize_message
from test_recording import STEP_NS, synthetic_episode
from visualization_msgs.msg import MarkerArray

from fb_evolution.live import (
    LiveFeed,
    LiveTopic,
    LiveView,
    LiveViewError,
    PortTaken,
    layout_path,
    port_hint,
)
from fb_evolution.nodes.bridge import BridgeProcess, bridge_topics
from fb_evolution.nodes.lockstep import RECORDED_TOPICS
from fb_evolution.recording import (
    RecordedMessage,
    fb_typestore,
    iter_bag_records,
    read_bag_topics,
    write_bag,
)
from fb_msgs.msg import EpisodeState

ODOM, STATE = "nav_msgs/msg/Odometry", "fb_msgs/msg/EpisodeState"


def feed_of(messages, extra=()):
    """A feed of the episode's topics (the arena latched, as the simulator offers it)."""
    types = {m.topic: m.msgtype for m in messages}
    topics = [LiveTopic(t, msgtype, t == "/arena") for t, msgtype in types.items()]
    return LiveFeed([*topics, *extra])


def stamped(message, ns):
    """The arena message with its markers stamped `ns`, as the simulator stamps them."""
    arena = deserialize_message(message.data, MarkerArray)
    for marker in arena.markers:
        marker.header.stamp.sec, marker.header.stamp.nanosec = divmod(ns, 1_000_000_000)
    return RecordedMessage(message.topic, message.msgtype, serialize_message(arena), ns)


@pytest.fixture(scope="module")
def episode_and_bag(tmp_path_factory):
    messages, qos, metadata, _, times = synthetic_episode()
    messages = [stamped(m, int(times[0])) if m.topic == "/arena" else m for m in messages]
    bag = write_bag(tmp_path_factory.mktemp("live") / "T1-EMO", messages, qos, metadata)
    return sorted(messages, key=lambda m: m.log_time_ns), bag, times


def test_the_feed_logs_what_the_bag_holds(episode_and_bag):
    messages, bag, _ = episode_and_bag
    feed = feed_of(messages)
    logged = [entry for message in messages for entry in feed.receive(message.topic, message.data)]
    by_topic = {}
    for entry in logged:
        by_topic.setdefault(entry.topic, []).append(entry)
    recorded = {}
    for record in iter_bag_records(bag):
        recorded.setdefault(record.topic, []).append(record)
    assert set(by_topic) == set(recorded)
    for topic, records in recorded.items():
        if topic == "/path":  # the bag's one path, at its end, is the live path's last
            assert by_topic[topic][-1].data == records[0].data
            assert len(by_topic[topic]) == len(recorded["/odom"])
            continue
        assert [(r.data, r.log_time_ns) for r in by_topic[topic]] == [
            (r.data, r.log_time_ns) for r in records
        ], topic
        assert {r.msgtype for r in by_topic[topic]} == {r.msgtype for r in records}
    # the path grows by one pose per odometry message, logged at its stamp
    typestore = fb_typestore()
    paths = [typestore.deserialize_cdr(e.data, "nav_msgs/msg/Path") for e in by_topic["/path"]]
    assert [len(p.poses) for p in paths] == list(range(1, len(recorded["/odom"]) + 1))
    assert [e.log_time_ns for e in by_topic["/path"]] == [r.log_time_ns for r in recorded["/odom"]]
    assert feed.latest["/arena"].data == recorded["/arena"][-1].data
    assert feed.latest["/path"].data == recorded["/path"][0].data
    assert feed.clock_ns == recorded["/clock"][-1].log_time_ns


def odometry(t, x):
    odom = Odometry(child_frame_id="base_link")
    odom.header.stamp.sec, odom.header.stamp.nanosec = divmod(t, 1_000_000_000)
    odom.header.frame_id = "odom"
    odom.pose.pose.position.x, odom.pose.pose.orientation.w = x, 1.0
    return serialize_message(odom)


def state(t, step):
    message = EpisodeState(step=step, task="T1")
    message.header.stamp.sec, message.header.stamp.nanosec = divmod(t, 1_000_000_000)
    return serialize_message(message)


def path_xs(feed):
    path = fb_typestore().deserialize_cdr(feed.latest["/path"].data, "nav_msgs/msg/Path")
    return [pose.pose.position.x for pose in path.poses]


@pytest.mark.parametrize("state_first", [True, False])
def test_the_path_restarts_at_each_episode_start_whatever_the_order(state_first):
    feed = LiveFeed([LiveTopic("/odom", ODOM), LiveTopic("/episode_state", STATE)])
    t = [STEP_NS * (k + 1) for k in range(8)]
    for k in range(4):  # the first episode: reset at t0, three steps
        feed.receive("/odom", odometry(t[k], 0.1 * k))
        feed.receive("/episode_state", state(t[k], k))
    assert path_xs(feed) == pytest.approx([0.0, 0.1, 0.2, 0.3])
    arrivals = [("/odom", odometry(t[4], 1.0)), ("/episode_state", state(t[4], 0))]
    for topic, data in arrivals if not state_first else arrivals[::-1]:
        logged = feed.receive(topic, data)
    assert path_xs(feed) == [1.0]
    assert logged[-1].topic == "/path" and logged[-1].log_time_ns == t[4]
    # a late message of the first episode extends nothing
    assert [m.topic for m in feed.receive("/odom", odometry(t[3], 0.3))] == ["/odom", "/tf"]
    feed.receive("/odom", odometry(t[5], 1.1))
    assert path_xs(feed) == pytest.approx([1.0, 1.1])


def test_a_clock_going_back_starts_a_new_timeline(episode_and_bag):
    messages, _, times = episode_and_bag
    feed = feed_of(messages)
    for message in messages:
        feed.receive(message.topic, message.data)
    assert feed.timeline == 0 and len(path_xs(feed)) == len(times)
    # The same episode again (another replay): the arena comes first, then /clock goes back.
    for message in messages[:2]:
        feed.receive(message.topic, message.data)
    assert [m.topic for m in messages[:2]] == ["/arena", "/clock"]
    assert feed.timeline == 1 and feed.clock_ns == times[0]
    assert set(feed.latest) == {"/arena"}  # the old path is gone, the new arena stays
    for message in messages[2:]:
        feed.receive(message.topic, message.data)
    assert feed.timeline == 1 and len(path_xs(feed)) == len(times)


def test_messages_without_a_stamp_are_logged_at_the_latest_clock(episode_and_bag):
    messages, _, _ = episode_and_bag
    feed = feed_of(messages, [LiveTopic("/cmd_vel_unstamped", "geometry_msgs/msg/Twist")])
    twist = serialize_message(Twist())
    assert feed.receive("/cmd_vel_unstamped", twist)[0].log_time_ns == 0
    for message in messages[:30]:
        feed.receive(message.topic, message.data)
    clock = max(m.log_time_ns for m in messages[:30] if m.topic == "/clock")
    assert feed.receive("/cmd_vel_unstamped", twist)[0].log_time_ns == clock


def test_what_the_feed_refuses():
    with pytest.raises(LiveViewError, match="unknown message type no_msgs/msg/Nothing"):
        LiveFeed([LiveTopic("/x", "no_msgs/msg/Nothing")])
    with pytest.raises(LiveViewError, match="several odometry topics"):
        LiveFeed([LiveTopic("/odom", ODOM), LiveTopic("/w1/odom", ODOM)])
    with pytest.raises(LiveViewError, match="/tf is derived from /odom"):
        LiveFeed([LiveTopic("/odom", ODOM), LiveTopic("/tf", "tf2_msgs/msg/TFMessage")])
    with pytest.raises(LiveViewError, match="/other is not a topic of the live view"):
        LiveFeed([LiveTopic("/odom", ODOM)]).receive("/other", b"")
    only_scans = LiveFeed([LiveTopic("/ir_scan", "sensor_msgs/msg/LaserScan")])
    assert set(only_scans.topics) == {"/ir_scan"}  # no odometry: no /tf, no /path


def test_the_server_takes_a_free_port_and_refuses_a_taken_one():
    feed = LiveFeed([LiveTopic("/odom", ODOM)])
    view = LiveView(feed, port=0)
    try:
        assert view.port > 0 and view.url == f"ws://127.0.0.1:{view.port}"
        assert set(view.channels) == {"/odom", "/tf", "/path"}
        with pytest.raises(
            PortTaken, match=f"cannot serve the live view on 127.0.0.1:{view.port}: .*in use"
        ):
            LiveView(LiveFeed([LiveTopic("/odom", ODOM)]), port=view.port)
        view.publish("/odom", odometry(STEP_NS, 0.5))
        assert path_xs(feed) == [0.5]
    finally:
        view.close()


def test_a_taken_port_names_the_option_of_the_program_that_started_the_bridge(tmp_path):
    """The bridge's own error names its --port; evolve's and replay's (a bridge in a child
    process) name their --live-port instead."""

    class Exited:
        log_path = tmp_path / "bridge.log"

        def output(self):
            return (
                "bridge: error: cannot serve the live view on 127.0.0.1:8765: Failed to bind "
                f"port: Address already in use (os error 98); {port_hint('--port')}\n"
            )

    bridge = object.__new__(BridgeProcess)  # no process started: its output is the above
    bridge.process, bridge.port_option = Exited(), "--live-port"
    error = bridge._failure("exited with status 1")
    assert isinstance(error, PortTaken)
    assert str(error).endswith("--live-port PORT, or --live-port 0 for any free one"), error
    assert "--port" not in str(error).replace("--live-port", "")


def layout():
    return json.loads(layout_path().read_text())


def leaves(node):
    return [node] if isinstance(node, str) else leaves(node["first"]) + leaves(node["second"])


def referenced_paths(panels):
    """(panel, topic, fields) of every message path the layout's panels read."""
    found = []
    for name, config in panels.items():
        for topic in config.get("topics", {}):
            found.append((name, topic, []))
        for series in config.get("paths", []):
            topic, *fields = series["value"].split(".")
            found.append((name, topic, fields))
        if "topicPath" in config:
            found.append((name, config["topicPath"], []))
    return found


def test_the_layout_reads_only_what_the_bridge_and_the_bags_have(episode_and_bag):
    _, bag, _ = episode_and_bag
    document = layout()
    panels = document["configById"]
    assert sorted(leaves(document["layout"])) == sorted(panels)
    assert {name.split("!")[0] for name in panels} == {"3D", "Plot", "RawMessages"}
    assert panels["3D!fb-maze"]["followTf"] == "odom"
    served = bridge_topics() | {"/tf", "/path"}
    bag_topics = read_bag_topics(bag)
    types = {
        name if name.startswith("/") else "/" + name: type_name
        for name, (_, type_name, _) in RECORDED_TOPICS.items()
    }
    typestore = fb_typestore()
    references = referenced_paths(panels)
    assert {topic for _, topic, _ in references} >= {
        "/arena",
        "/ir_scan",
        "/light_scan",
        "/path",
        "/episode_state",
    }
    for panel, topic, fields in references:
        assert topic in served, (panel, topic)
        assert topic in bag_topics, (panel, topic)
        msgtype = types.get(topic, bag_topics[topic].msgtype)
        for field in fields:  # each field exists in the message definition
            names = dict(typestore.fielddefs[msgtype][1])
            assert field in names, (panel, topic, field)
            _, spec = names[field]
            msgtype = spec if isinstance(spec, str) else msgtype
    plotted = [fields for name, _, fields in references if name.startswith("Plot")]
    assert ["left_wheel_speed"] in plotted and ["result", "f2_light_reaching"] in plotted
