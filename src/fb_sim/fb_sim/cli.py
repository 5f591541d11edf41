"""What the command-line front ends of fb_sim (`acceptance`, `families`) share: argparse types
for the numbers they take."""

from __future__ import annotations

import argparse


def positive_int(text: str) -> int:
    """argparse type: an integer >= 1."""
    value = int(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be at least 1, got {value}")
    return value


def seed_value(text: str) -> int:
    """argparse type: a seed, an integer >= 0."""
    value = int(text)
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be >= 0, got {value}")
    return value


def fraction(text: str) -> float:
    """argparse type: a fraction in [0, 1]."""
    value = float(text)
    if not 0 <= value <= 1:
        raise argparse.ArgumentTypeError(f"must be a fraction in [0, 1], got {value}")
    return value


def length(text: str) -> float:
    """argparse type: a positive length in m."""
    value = float(text)
    if not value > 0:
        raise argparse.ArgumentTypeError(f"must be a positive length in m, got {value}")
    return value
