"""Vectorised 2-D geometry of the arena: rays, points and segments against wall segments.

Walls are segments (W, 4) as rows [x1, y1, x2, y2] (m). Leading shapes `...` broadcast together;
every function returns one value per (..., wall). `ray_segment_distances` also takes per-ray wall
sets (..., W, 4) that broadcast with the rays.
"""

from __future__ import annotations

import numpy as np


def norm(dx: np.ndarray, dy: np.ndarray) -> np.ndarray:
    """sqrt(dx^2 + dy^2) elementwise. Used instead of np.hypot, whose last bit differs from
    the scalar reference's arithmetic (sqrt is correctly rounded everywhere)."""
    distance: np.ndarray = np.sqrt(dx * dx + dy * dy)
    return distance


def _cross(ax: np.ndarray, ay: np.ndarray, bx: np.ndarray, by: np.ndarray) -> np.ndarray:
    cross: np.ndarray = ax * by - ay * bx
    return cross


def _split(segments: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    s = np.asarray(segments, dtype=np.float64)
    return s[..., 0], s[..., 1], s[..., 2] - s[..., 0], s[..., 3] - s[..., 1]


def _line_parameters(
    origins: np.ndarray, dx: np.ndarray, dy: np.ndarray, segments: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Where o + t d meets p + u e: origins (..., 2), d = (dx, dy) (..., 1), segments (W, 4)
    -> (t, u, parallel), each (..., W); t and u are meaningless where parallel."""
    px, py, ex, ey = _split(segments)
    wx = px - np.asarray(origins)[..., 0, np.newaxis]
    wy = py - np.asarray(origins)[..., 1, np.newaxis]
    denom = _cross(dx, dy, ex, ey)
    parallel = denom == 0.0
    safe = np.where(parallel, 1.0, denom)
    return _cross(wx, wy, ex, ey) / safe, _cross(wx, wy, dx, dy) / safe, parallel


def ray_segment_distances(
    origins: np.ndarray, directions: np.ndarray, segments: np.ndarray
) -> np.ndarray:
    """Distance along each ray to each segment: origins (..., 2), unit directions (..., 2),
    segments (W, 4) or (..., W, 4) -> (..., W); inf where the ray misses (or runs parallel to)
    the segment.

    A hit is o + t d = p + u e with t >= 0 and 0 <= u <= 1 (segment ends included).
    """
    dx = np.asarray(directions)[..., 0, np.newaxis]
    dy = np.asarray(directions)[..., 1, np.newaxis]
    t, u, parallel = _line_parameters(origins, dx, dy, segments)
    hit = ~parallel & (t >= 0.0) & (u >= 0.0) & (u <= 1.0)
    return np.where(hit, t, np.inf)


def point_segment_distances(points: np.ndarray, segments: np.ndarray) -> np.ndarray:
    """Euclidean distance from each point to each segment: points (..., 2), segments (W, 4)
    -> (..., W)."""
    px, py, ex, ey = _split(segments)
    x = np.asarray(points)[..., 0, np.newaxis]
    y = np.asarray(points)[..., 1, np.newaxis]
    length2 = ex * ex + ey * ey
    s = np.clip(((x - px) * ex + (y - py) * ey) / length2, 0.0, 1.0)
    return norm(x - (px + s * ex), y - (py + s * ey))


def segments_cross(starts: np.ndarray, ends: np.ndarray, segments: np.ndarray) -> np.ndarray:
    """Whether the segment start->end meets each wall segment (touching counts):
    starts (..., 2), ends (..., 2), segments (W, 4) -> bool (..., W). Parallel pairs never meet."""
    dx = np.asarray(ends)[..., 0, np.newaxis] - np.asarray(starts)[..., 0, np.newaxis]
    dy = np.asarray(ends)[..., 1, np.newaxis] - np.asarray(starts)[..., 1, np.newaxis]
    t, u, parallel = _line_parameters(starts, dx, dy, segments)
    meet: np.ndarray = ~parallel & (t >= 0.0) & (t <= 1.0) & (u >= 0.0) & (u <= 1.0)
    return meet


def line_of_sight(starts: np.ndarray, ends: np.ndarray, segments: np.ndarray) -> np.ndarray:
    """Whether no wall meets the segment start->end: starts, ends (..., 2) -> bool (...)."""
    if len(segments) == 0:
        return np.ones(np.broadcast_shapes(np.shape(starts), np.shape(ends))[:-1], dtype=bool)
    clear: np.ndarray = np.asarray(~segments_cross(starts, ends, segments).any(axis=-1))
    return clear
