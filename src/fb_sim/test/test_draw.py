"""Drawings of the arena: the family figure with the source route, and the command line."""

import math

import numpy as np
import pytest

from fb_sim.draw import ROUTE_COLOUR, draw_arena, draw_family, draw_source_route, main
from fb_sim.routes import FreeSpace, source_route


def test_the_source_route_is_drawn_through_the_route_s_nodes(shipped_arena, rover):
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots()
    draw_arena(ax, shipped_arena, "source", rover)
    length = draw_source_route(ax, shipped_arena, "source", rover)
    space = FreeSpace(shipped_arena, rover.radius)
    route = source_route(space, shipped_arena)
    assert length == route.length
    dotted = [line for line in ax.get_lines() if line.get_linestyle() == ":"]
    assert len(dotted) == 1 and dotted[0].get_color() == ROUTE_COLOUR
    assert np.array_equal(dotted[0].get_xydata(), space.points[list(route.nodes)])
    # every light numbered by its place in the route's order
    labels = {text.get_text(): text.get_position() for text in ax.texts}
    lights = shipped_arena.task("source").lights
    assert set(labels) == {str(k) for k in range(1, len(lights) + 1)}
    for rank, k in enumerate(route.order, start=1):
        assert labels[str(rank)] == pytest.approx(tuple(lights[k]))
    plt.close(fig)


def test_an_unreachable_source_light_draws_no_route(rover):
    import matplotlib.pyplot as plt
    from sim_fixtures import box, make_arena

    arena = make_arena(
        walls=[*box(0.0, 0.0, 0.6, 0.3), *box(0.4, 0.05, 0.55, 0.25)],
        start=(0.1, 0.15, 0.0),
        tasks={"source": {"kind": "source", "lights": [[0.2, 0.15], [0.475, 0.15]]}},
    )
    fig, ax = plt.subplots()
    assert draw_source_route(ax, arena, "source", rover) == math.inf
    assert not [line for line in ax.get_lines() if line.get_linestyle() == ":"]
    plt.close(fig)


def test_the_command_writes_the_family_png(tmp_path, capsys, shipped_arena, monkeypatch):
    from fb_sim import draw

    calls = []
    original = draw.draw_source_route
    monkeypatch.setattr(
        draw, "draw_source_route", lambda *args: calls.append(args[2]) or original(*args)
    )
    out = tmp_path / "arena.png"
    assert main([str(out)]) == 0
    assert f"wrote {out}" in capsys.readouterr().out
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert [task.name for task in calls] == ["source"]  # the source panel only
    plain = draw_family(shipped_arena, tmp_path / "plain.png", source_routes=False)
    assert plain.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert main([str(tmp_path / "no-route.png"), shipped_arena.source_file, "--no-route"]) == 0
    assert (tmp_path / "no-route.png").exists()
    assert len(calls) == 1  # neither drew a route
