"""The monitor's view without ROS: bars, ranges, rates and a whole rendered snapshot."""

import math

import pytest

from fb_sim.monitor_view import (
    BAR_WIDTH,
    NO_MESSAGES,
    EpisodeView,
    Pose,
    RateEstimator,
    ScanView,
    Snapshot,
    TopicStatus,
    activation_bar,
    format_range,
    format_rate,
    heading_degrees,
    render,
)

ANGLES = tuple(k * math.pi / 4.0 for k in range(8))


def test_bars_have_a_fixed_width_and_a_length_proportional_to_the_activation():
    assert activation_bar(0.0) == " " * BAR_WIDTH
    assert activation_bar(1.0) == "█" * BAR_WIDTH
    assert activation_bar(0.5) == "█" * 5 + " " * 5
    assert activation_bar(0.55) == "█" * 5 + "▌" + " " * 4  # half a block: eighths resolve
    assert activation_bar(2.0) == activation_bar(1.0)  # clamped
    assert activation_bar(-1.0) == activation_bar(0.0)
    assert activation_bar(math.nan) == " " * BAR_WIDTH
    assert activation_bar(0.25, width=4) == "█   "


def test_ranges_show_in_cm_and_none_for_infinity():
    assert format_range(math.inf) == "none"
    assert format_range(0.0) == "0.0 cm"
    assert format_range(0.0376) == "3.8 cm"
    assert format_range(math.nan) == "?"


def test_rate_of_a_steady_publisher_is_its_frequency():
    estimator = RateEstimator(window=2.0)
    for k in range(100):  # 20 Hz for 5 s
        estimator.add(10.0 + k * 0.05)
    assert estimator.rate(now=14.95) == pytest.approx(20.0)
    assert estimator.count == 100


def test_rate_follows_a_change_of_frequency_within_the_window():
    estimator = RateEstimator(window=1.0)
    arrivals = [k * 0.1 for k in range(20)] + [2.0 + k * 0.02 for k in range(1, 101)]
    for arrival in arrivals:
        estimator.add(arrival)
    assert estimator.rate(now=4.0) == pytest.approx(50.0)


def test_rate_is_none_with_fewer_than_two_arrivals_in_the_window():
    estimator = RateEstimator(window=1.0)
    assert estimator.rate(now=0.0) is None
    estimator.add(0.0)
    assert estimator.rate(now=0.5) is None
    estimator.add(0.5)
    assert estimator.rate(now=0.5) == pytest.approx(2.0)
    assert estimator.rate(now=3.0) is None  # both aged out
    assert estimator.count == 2 and estimator.last == 0.5
    with pytest.raises(ValueError):
        RateEstimator(window=0.0)


def test_rate_text_says_no_messages_silent_or_hz():
    assert format_rate(TopicStatus("/odom"), 2.0) == NO_MESSAGES
    assert format_rate(TopicStatus("/odom", 1, None, 0.1), 2.0) == "1 msg"
    assert format_rate(TopicStatus("/odom", 40, 19.96, 0.05), 2.0) == "20.0 Hz (40 msgs)"
    assert format_rate(TopicStatus("/odom", 40, None, 3.25), 2.0) == "silent 3.2 s (40 msgs)"


def test_heading_is_wrapped_to_half_open_degrees():
    assert heading_degrees(math.pi) == pytest.approx(180.0)
    assert heading_degrees(-math.pi) == pytest.approx(180.0)
    assert heading_degrees(3 * math.pi / 2) == pytest.approx(-90.0)


def _snapshot() -> Snapshot:
    ir = ScanView(
        ANGLES,
        (0.0, 0.5, 1.0, 0.0, 0.0, 0.0, 0.0, 0.25),
        (math.inf, 0.0652, 0.028, math.inf, math.inf, math.inf, math.inf, 0.08),
    )
    light = ScanView(
        ANGLES,
        (0.0, 0.0, 0.75, 0.0, 0.0, 0.0, 0.0, 0.0),
        (math.inf, math.inf, 0.25) + (math.inf,) * 5,
    )
    episode = EpisodeView(
        task="T1",
        step=42,
        max_steps=200,
        x=0.9,
        y=0.1,
        theta=math.pi,
        left_wheel_speed=0.004,
        right_wheel_speed=-0.001,
        lights_on=(False, True, False, False),
        lights_reached=1,
        crashed=False,
        done=False,
        f1_obstacle_avoidance=0.1234,
        f2_light_reaching=2.5,
        target_time=1.0,
    )
    topics = (TopicStatus("/x/ir_scan", 40, 20.0, 0.01), TopicStatus("/x/cmd_vel"))
    return Snapshot(
        sim_time=210.0,
        episode=episode,
        pose=Pose(1.25, -0.5, math.pi / 2),
        ir=ir,
        light=light,
        command_wheels=(0.005, -0.0025),
        topics=topics,
        elapsed=3.0,
    )


def test_a_rendered_snapshot_shows_its_numbers_and_bars():
    text = render(_snapshot(), window=2.0, title="fb monitor  /x")
    lines = text.split("\n")
    assert lines[0].startswith("fb monitor  /x")
    assert "step 42/200" in text and "sim time 210.000 s" in text and "task T1" in text
    assert "x +1.2500 m" in text and "y -0.5000 m" in text and "heading  +90.0°" in text
    assert "(odom)" in text
    assert "commanded (cmd_vel) L +0.500  R -0.250 cm/s" in text
    assert "applied L +0.400  R -0.100 cm/s" in text
    assert "lights reached 1" in text and "lit 1/4" in text
    assert "F1 0.1234" in text and "F2 2.5000" in text
    assert "crashed no" in text and "done no" in text
    sensor_rows = [line for line in lines if "│" in line][1:]
    assert len(sensor_rows) == 8
    ir_cells = [row.split("│")[0] for row in sensor_rows]
    light_cells = [row.split("│")[1] for row in sensor_rows]
    assert "█" not in ir_cells[0] and "0.000" in ir_cells[0] and "none" in ir_cells[0]
    assert ir_cells[1].count("█") == 5 and "0.500" in ir_cells[1] and "6.5 cm" in ir_cells[1]
    assert ir_cells[2].count("█") == 10 and "1.000" in ir_cells[2] and "2.8 cm" in ir_cells[2]
    assert light_cells[2].count("█") == 7 and "0.750" in light_cells[2]
    assert "25.0 cm" in light_cells[2]
    assert [cell.split("°")[0].strip() for cell in ir_cells] == [str(45 * k) for k in range(8)]
    assert "/x/ir_scan  20.0 Hz (40 msgs)" in text
    assert f"/x/cmd_vel  {NO_MESSAGES}" in text


def test_an_empty_snapshot_says_no_messages_yet_everywhere():
    text = render(Snapshot(topics=(TopicStatus("/clock"),)))
    assert text.count(NO_MESSAGES) >= 6  # episode, pose, wheels, IR, light, the topic
    assert "step —" in text and "sim time —" in text


def test_pose_falls_back_to_the_episode_state_without_odometry():
    snapshot = _snapshot()
    text = render(Snapshot(episode=snapshot.episode))
    assert "x +0.9000 m" in text and "heading +180.0°" in text and "(episode_state)" in text
