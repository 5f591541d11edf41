"""Each test session here gets its own ROS domain, host-local (fb_common.isolation)."""

import pytest

from fb_common.isolation import isolated_ros_domain


@pytest.fixture(scope="session", autouse=True)
def ros_domain():
    with isolated_ros_domain() as claim:
        yield claim
