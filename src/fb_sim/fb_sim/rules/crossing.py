"""Where a line from a point meets a wall: the one crossing arithmetic of the compiled rules,
used by the IR beams' exact trace (fb_sim.rules.ir) and the light's line of sight
(fb_sim.rules.light). The oracle (fb_sim.reference) writes the same arithmetic out on its own.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def wall_crossing(
    x: float, y: float, dx: float, dy: float, walls: np.ndarray, m: int
) -> tuple[bool, float, float]:  # pragma: no cover - compiled
    """The line (x, y) + t (dx, dy) against wall m of walls (W, 4) [x0, y0, ex, ey] (its start
    and its extent): (False, 0, 0) when they are parallel, else (True, t, u) with the wall's
    point (x0, y0) + u (ex, ey) on the line. A ray hits the wall for t >= 0 and 0 <= u <= 1; the
    segment to (x + dx, y + dy) crosses it for 0 <= t <= 1 and 0 <= u <= 1 (touching counts)."""
    wx = walls[m, 0] - x
    wy = walls[m, 1] - y
    ex = walls[m, 2]
    ey = walls[m, 3]
    denom = dx * ey - dy * ex
    if denom == 0.0:
        return False, 0.0, 0.0
    return True, (wx * ey - wy * ex) / denom, (wx * dy - wy * dx) / denom


__all__ = ["wall_crossing"]
