"""Collision of one rover: the body touching a wall at the end of a step (the rule: the package
README, "The rules", item 5). Only the walls listed for the centre's near-grid cell
(World.col_*) can touch it."""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def touches_wall(  # pragma: no cover - compiled
    walls: np.ndarray,
    col_start: np.ndarray,
    col_items: np.ndarray,
    cell: int,
    radius: float,
    x: float,
    y: float,
) -> bool:
    """Whether the body of `radius` centred at (x, y) touches a wall (centre-to-segment distance
    <= radius): walls, col_start, col_items are World's, cell the centre's near-grid cell."""
    for j in range(col_start[cell], col_start[cell + 1]):
        m = col_items[j]
        px = walls[m, 0]
        py = walls[m, 1]
        ex = walls[m, 2]
        ey = walls[m, 3]
        sp = ((x - px) * ex + (y - py) * ey) / walls[m, 4]
        sp = min(max(sp, 0.0), 1.0)
        ax = x - (px + sp * ex)
        ay = y - (py + sp * ey)
        if math.sqrt(ax * ax + ay * ay) <= radius:
            return True
    return False


__all__ = ["touches_wall"]
