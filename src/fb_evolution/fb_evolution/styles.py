"""How the figures of a run (report) and of a study (study_report) draw each start: one colour,
marker and line style per start, the same in every figure of the run or study.

The colours are Paul Tol's "muted" qualitative scheme (distinct for the common kinds of colour
blindness, and on white) and a dark grey: ten colours, so ten starts never share one. EMO, ESO,
random, EMO-CMA and auto keep their colour whatever else is drawn; any other start (a study's
further source tasks, its automatic-choice rules) takes the first colour no start of the list
holds. Past ten starts colours repeat, but never with the same marker and line style. The
markers and line styles also tell apart curves that coincide (a dashed line over a solid one,
markers staggered along each curve).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

PALETTE = (
    "#CC6677",  # rose
    "#117733",  # green
    "#332288",  # indigo
    "#AA4499",  # purple
    "#44AA99",  # teal
    "#999933",  # olive
    "#882255",  # wine
    "#88CCEE",  # cyan
    "#DDCC77",  # sand
    "#555555",  # dark grey
)
MARKERS = ("o", "s", "^", "D", "v", "P", "X", "*", "<", ">", "h")
LINESTYLES: tuple[Any, ...] = ("-", "--", ":", "-.", (0, (5, 1)), (0, (3, 1, 1, 1, 1, 1)))
PREFERRED = {"EMO": 0, "ESO": 1, "random": 2, "EMO-CMA": 3, "auto": 4}
"""The slot (colour, marker, line style) of the paper's starts and the project's own."""
FONT_SIZE = 8
"""Legends and notes of every figure (readable at the saved size)."""


@dataclass(frozen=True)
class StartStyle:
    colour: str
    marker: str
    linestyle: Any


def _style(slot: int) -> StartStyle:
    return StartStyle(
        PALETTE[slot % len(PALETTE)],
        MARKERS[slot % len(MARKERS)],
        LINESTYLES[slot % len(LINESTYLES)],
    )


def start_styles(starts: Sequence[str]) -> dict[str, StartStyle]:
    """start -> its style, for every start of `starts` (all of a run's or a study's starts, so
    that each figure of it draws a start alike): PREFERRED's slots, then the other starts in
    the order given, each in the first slot no start holds. Deterministic."""
    slots: dict[str, int] = {s: PREFERRED[s] for s in starts if s in PREFERRED}
    taken = set(slots.values())
    free = (slot for slot in range(10**6) if slot not in taken)
    for start in starts:
        if start not in slots:
            slots[start] = next(free)
    return {start: _style(slots[start]) for start in starts}


__all__ = ["FONT_SIZE", "MARKERS", "PALETTE", "StartStyle", "start_styles"]
