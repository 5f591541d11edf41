"""The rover's body and sensor layout (the paper's Table 1), loaded from a validated YAML file."""

from __future__ import annotations

import math
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from fb_common.config import ConfigReader, load_yaml
from fb_common.units import DEG


@dataclass(frozen=True)
class SensorRing:
    """`count` sensors evenly spaced counter-clockwise from the heading (sensor 0 looks ahead).

    `range` in m (IR: from the body surface; light: from the centre), `fov` full width in rad.
    """

    count: int
    range: float
    fov: float

    @property
    def angles(self) -> npt.NDArray[np.float64]:
        """Sensor directions relative to the heading, rad: k * 2 pi / count, shape (count,)."""
        return np.arange(self.count, dtype=np.float64) * (2.0 * math.pi / self.count)


@dataclass(frozen=True)
class RoverSpec:
    """A round differential-drive rover; lengths in m, speeds in m/s (wheel surface speed)."""

    body_diameter: float
    wheel_diameter: float
    wheelbase: float
    max_wheel_speed: float
    ir: SensorRing
    light: SensorRing

    @property
    def radius(self) -> float:
        """Body radius, m (collision and light-reaching distance)."""
        return self.body_diameter / 2.0

    @property
    def input_count(self) -> int:
        """Network inputs: the IR activations, then the light activations."""
        return self.ir.count + self.light.count


DEFAULT_ROVER_FILE = "rover.yaml"


def default_rover_path() -> Path:
    """The rover file shipped in the package (fb_controller/config/rover.yaml)."""
    return Path(str(resources.files("fb_controller") / "config" / DEFAULT_ROVER_FILE))


def load_rover(path: str | Path | None = None) -> RoverSpec:
    """Load and validate a rover file (default: the shipped one); raises ConfigError."""
    path = default_rover_path() if path is None else Path(path)
    check = ConfigReader(path)
    data = check.mapping(
        load_yaml(path),
        "",
        required=("body_diameter", "wheel_diameter", "wheelbase", "max_wheel_speed", "ir", "light"),
    )
    positive: dict[str, Any] = {"minimum": 0.0, "min_inclusive": False}
    rings = {}
    for name in ("ir", "light"):
        ring = check.mapping(data[name], name, required=("count", "range", "fov_deg"))
        rings[name] = SensorRing(
            count=check.integer(ring["count"], f"{name}.count", minimum=1, maximum=360),
            range=check.number(ring["range"], f"{name}.range", **positive),
            fov=check.number(
                ring["fov_deg"], f"{name}.fov_deg", minimum=0.0, maximum=360.0, min_inclusive=False
            )
            * DEG,
        )
    return RoverSpec(
        body_diameter=check.number(data["body_diameter"], "body_diameter", **positive),
        wheel_diameter=check.number(data["wheel_diameter"], "wheel_diameter", **positive),
        wheelbase=check.number(data["wheelbase"], "wheelbase", **positive),
        max_wheel_speed=check.number(data["max_wheel_speed"], "max_wheel_speed", **positive),
        ir=rings["ir"],
        light=rings["light"],
    )
