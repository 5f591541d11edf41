"""The lockstep driver's recording without a graph: a captured message's stamp read from its CDR
bytes equals the stamp of the message deserialised, for every recorded topic's type."""

import pytest
from builtin_interfaces.msg import Time
from rclpy.serialization import serialize_message
from rosgraph_msgs.msg import Clock
from visualization_msgs.msg import Marker, MarkerArray

from fb_evolution.nodes.lockstep import RECORDED_TOPICS, _stamp_ns, cdr_stamp_ns

STAMPS = [
    Time(sec=0, nanosec=0),
    Time(sec=5, nanosec=0),
    Time(sec=1_000_005, nanosec=999_999_999),
    Time(sec=2**31 - 1, nanosec=1),
    Time(sec=-3, nanosec=7),
]


def stamped(msg_type, stamp):
    msg = msg_type()
    if msg_type is Clock:
        msg.clock = stamp
    elif msg_type is MarkerArray:
        marker = Marker(ns="walls", id=0, type=Marker.LINE_LIST)
        marker.header.stamp, marker.header.frame_id = stamp, "odom"
        msg.markers = [marker, Marker(ns="lights", id=1)]
    else:
        msg.header.stamp, msg.header.frame_id = stamp, "a frame id of some length"
    return msg


@pytest.mark.parametrize("topic", sorted(RECORDED_TOPICS))
@pytest.mark.parametrize("stamp", STAMPS, ids=lambda t: f"{t.sec}.{t.nanosec}")
def test_the_stamp_read_from_cdr_is_the_deserialised_one(topic, stamp):
    msg_type = RECORDED_TOPICS[topic][0]
    msg = stamped(msg_type, stamp)
    data = serialize_message(msg)
    assert cdr_stamp_ns(data, msg_type) == _stamp_ns(msg) == stamp.sec * 10**9 + stamp.nanosec


def test_an_empty_marker_array_and_an_unknown_encoding_are_handled():
    assert cdr_stamp_ns(serialize_message(MarkerArray()), MarkerArray) == 0
    data = bytearray(serialize_message(stamped(Clock, STAMPS[2])))
    data[1] = 0x09  # not plain CDR: deserialised (rclpy reads it all the same)
    assert cdr_stamp_ns(bytes(data), Clock) == 1_000_005_999_999_999
