"""The rover file: the shipped one is the paper's, a bad one names its field."""

import math

import pytest

from fb_common.config import ConfigError
from fb_controller.rover import load_rover


def test_shipped_rover_is_the_papers():
    rover = load_rover()
    assert rover.body_diameter == 0.055 and rover.radius == 0.0275
    assert rover.wheelbase == 0.055 and rover.max_wheel_speed == 0.005
    assert rover.ir.count == 8 and rover.ir.range == 0.075
    assert rover.light.count == 8 and rover.light.range == 1.0
    assert rover.ir.fov == pytest.approx(math.radians(6))
    assert rover.light.fov == pytest.approx(math.radians(30))
    assert rover.ir.angles[2] == pytest.approx(math.pi / 2)
    assert rover.input_count == 16


def test_bad_rover_file_names_the_field(tmp_path):
    path = tmp_path / "rover.yaml"
    path.write_text(
        "body_diameter: 0.055\nwheel_diameter: 0.01\nwheelbase: 0.055\nmax_wheel_speed: 0\n"
        "ir: {count: 8, range: 0.075, fov_deg: 6}\nlight: {count: 8, range: 1.0, fov_deg: 30}\n"
    )
    with pytest.raises(ConfigError, match=r"rover.yaml: field 'max_wheel_speed'"):
        load_rover(path)
    path.write_text(path.read_text().replace("max_wheel_speed: 0\n", "max_wheel_speed: 0.005\n"))
    assert load_rover(path).max_wheel_speed == 0.005
    path.write_text(path.read_text().replace("count: 8, range: 1.0", "count: 8.5, range: 1.0"))
    with pytest.raises(ConfigError, match=r"field 'light.count'"):
        load_rover(path)
