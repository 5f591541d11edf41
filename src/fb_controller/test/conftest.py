"""Each test session here gets its own ROS domain, host-local (fb_controller.isolation)."""

import pytest

from fb_controller.isolation import isolated_ros_domain


@pytest.fixture(scope="session", autouse=True)
def ros_domain():
    with isolated_ros_domain() as claim:
        yield claim
