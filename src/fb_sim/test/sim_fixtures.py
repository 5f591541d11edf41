"""Hand-made arenas for fb_sim tests, built from plain data (as if read from YAML)."""

from fb_controller.rover import load_rover
from fb_sim.arena import parse_arena


def box(xmin, ymin, xmax, ymax):
    """The four walls of a rectangle, as arena wall rows."""
    return [
        [xmin, ymin, xmax, ymin],
        [xmax, ymin, xmax, ymax],
        [xmax, ymax, xmin, ymax],
        [xmin, ymax, xmin, ymin],
    ]


def arena_data(walls=None, tasks=None, start=(0.1, 0.1, 0.0), max_steps=200):
    """Plain arena data (as from YAML) for parse_arena; a 2 m x 2 m box by default."""
    return {
        "name": "fixture",
        "walls": walls if walls is not None else box(0.0, 0.0, 2.0, 2.0),
        "start": {"x": start[0], "y": start[1], "theta": start[2]},
        "episode": {"step_duration": 5.0, "max_steps": max_steps, "light_reward": 50.0},
        "tasks": tasks
        if tasks is not None
        else {"source": {"kind": "source", "lights": [[1.5, 1.5]]}},
    }


def make_arena(**kwargs):
    return parse_arena(arena_data(**kwargs), "fixture.yaml", load_rover())
