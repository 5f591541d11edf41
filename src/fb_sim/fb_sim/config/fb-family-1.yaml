# The maze shared by all tasks, and the tasks (fb_sim.arena validates this file on load).
# Units: metres and radians. Drawn by `python -m fb_sim.draw` into src/fb_sim/docs/arena.png;
# the layout and the design rules are explained in src/fb_sim/README.md.
#
# The maze is laid out on a grid of 15 cm cells (8 columns x 6 rows, 1.20 m x 0.90 m); column c,
# row r is the square x in [0.15 c, 0.15 (c + 1)], y in [0.15 r, 0.15 (r + 1)]; its centre is
# (0.15 c + 0.075, 0.15 r + 0.075). Row 5 is the top. Letters are rooms and corridors, '#' is solid:
#
#   r5   A T T T T T T B     T  top corridor;  A top-left narrow room;  B right-top narrow room
#   r4   A # # K # # # B     K  connector from the middle corridor up to the top corridor
#   r3   L L M M M M # #     M  middle corridor;  L large room (below A), doors to M and to W
#   r2   L L # # # P # #     P  side corridor from the bottom corridor up to the middle corridor
#   r1   L L # # # P # #
#   r0   W W W W W W W S     W  bottom corridor;  S the start, facing left (west)
#        c0  ...       c7
#
# Corridors and doorways are one cell (15 cm) wide: a centred rover (5.5 cm) is 4.75 cm from
# each wall and reads IR 0.37 on both sides. Lights sit at cell centres (7.5 cm from the walls).
name: fb-family-1

walls:  # [x1, y1, x2, y2]; the outer frame first
  - [0.0, 0.0, 1.2, 0.0]
  - [1.2, 0.0, 1.2, 0.9]
  - [1.2, 0.9, 0.0, 0.9]
  - [0.0, 0.9, 0.0, 0.0]
  - [0.0, 0.15, 0.15, 0.15]
  - [0.3, 0.15, 0.75, 0.15]
  - [0.9, 0.15, 1.2, 0.15]
  - [0.3, 0.45, 0.75, 0.45]
  - [0.0, 0.6, 0.45, 0.6]
  - [0.6, 0.6, 0.9, 0.6]
  - [1.05, 0.6, 1.2, 0.6]
  - [0.15, 0.75, 0.45, 0.75]
  - [0.6, 0.75, 1.05, 0.75]
  - [0.15, 0.6, 0.15, 0.75]
  - [0.3, 0.15, 0.3, 0.45]
  - [0.45, 0.6, 0.45, 0.75]
  - [0.6, 0.6, 0.6, 0.75]
  - [0.75, 0.15, 0.75, 0.45]
  - [0.9, 0.15, 0.9, 0.6]
  - [1.05, 0.6, 1.05, 0.75]

start: {x: 1.125, y: 0.075, theta: 3.141592653589793}  # bottom-right corner, facing left

episode:
  step_duration: 5.0   # s (Table 1: simulation time step)
  max_steps: 200       # 1000 s of Table 1 at 5 s a step
  light_reward: 50.0   # H of F2 (eq. 2)

tasks:  # source: lights all on, any order; target: a hidden trail, lit one at a time in order
  source:
    kind: source
    description: "all 13 lights on: every corridor and room has at least one"
    lights:
      - [0.975, 0.075]  # cell c6 r0
      - [0.525, 0.075]  # cell c3 r0
      - [0.075, 0.075]  # cell c0 r0
      - [0.825, 0.375]  # cell c5 r2
      - [0.675, 0.525]  # cell c4 r3
      - [0.375, 0.525]  # cell c2 r3
      - [0.525, 0.675]  # cell c3 r4
      - [0.825, 0.825]  # cell c5 r5
      - [0.225, 0.825]  # cell c1 r5
      - [0.075, 0.675]  # cell c0 r4
      - [1.125, 0.675]  # cell c7 r4
      - [0.075, 0.375]  # cell c0 r2
      - [0.225, 0.225]  # cell c1 r1
  T1:
    kind: target
    description: "up the side corridor, the middle corridor and the connector, west along the top corridor, into the top-left narrow room"
    trail:
      - [0.825, 0.225]  # cell c5 r1
      - [0.525, 0.525]  # cell c3 r3
      - [0.225, 0.825]  # cell c1 r5
      - [0.075, 0.675]  # cell c0 r4
  T2:
    kind: target
    description: "up the side corridor, west along the middle corridor, into the large room below the top-left narrow room"
    trail:
      - [0.825, 0.225]  # cell c5 r1
      - [0.675, 0.525]  # cell c4 r3
      - [0.225, 0.525]  # cell c1 r3
      - [0.075, 0.225]  # cell c0 r1
  T3:
    kind: target
    description: "up the side corridor, west along the middle corridor, across the large room, out of its bottom door and east"
    trail:
      - [0.825, 0.225]  # cell c5 r1
      - [0.525, 0.525]  # cell c3 r3
      - [0.075, 0.375]  # cell c0 r2
      - [0.375, 0.075]  # cell c2 r0
  T4:
    kind: target
    description: "into the large room from the bottom corridor, out into the middle corridor, up the connector, east along the top corridor"
    trail:
      - [0.525, 0.075]  # cell c3 r0
      - [0.225, 0.225]  # cell c1 r1
      - [0.375, 0.525]  # cell c2 r3
      - [0.825, 0.825]  # cell c5 r5
  T5:
    kind: target
    description: "up the side corridor and the connector, east along the top corridor, inside the right-top narrow room"
    trail:
      - [0.825, 0.225]  # cell c5 r1
      - [0.675, 0.525]  # cell c4 r3
      - [0.525, 0.825]  # cell c3 r5
      - [1.125, 0.675]  # cell c7 r4
  T6:
    kind: target
    description: "into the large room from below, east along the middle corridor, back to the connector, up into the top corridor"
    trail:
      - [0.525, 0.075]  # cell c3 r0
      - [0.225, 0.375]  # cell c1 r2
      - [0.675, 0.525]  # cell c4 r3
      - [0.525, 0.825]  # cell c3 r5
