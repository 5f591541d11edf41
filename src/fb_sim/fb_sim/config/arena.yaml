# The maze shared by all tasks, and the tasks (fb_sim.arena validates this file on load).
# Units: metres and radians. Drawn by `python -m fb_sim.draw` into src/fb_sim/docs/arena.png;
# the layout and the design rules are explained in src/fb_sim/README.md. The first shipped
# family, fb-family-1, is kept byte for byte in fb-family-1.yaml beside this file.
#
# The maze is laid out on a grid of 15 cm cells (6 columns x 5 rows, 0.90 m x 0.75 m); column c,
# row r is the square x in [0.15 c, 0.15 (c + 1)], y in [0.15 r, 0.15 (r + 1)]; its centre is
# (0.15 c + 0.075, 0.15 r + 0.075). Row 4 is the top. Letters are rooms and corridors, '#' is solid:
#
#   r4   A # T T T B     T  top corridor, a dead end at its west end;  B right-top narrow room
#   r3   A # # K # B     A  top-left narrow room (door at its bottom, from L);  K connector
#   r2   L L M M P #     M  middle corridor, from L east to K;  L large room (below A)
#   r1   L L # # P #     P  niche: a dead-end side corridor up from the bottom corridor
#   r0   W W W W W S     W  bottom corridor;  S the start, facing left (west)
#        c0  ...   c5
#
# Doors: W -> L at c0 (L's bottom left), L -> A at c0 (A's bottom), L -> M at r2 (L's top right),
# M -> K -> T at c3, T -> B at r4 (B's top left), W -> P at c4. P and M are not joined: a wall
# runs between c4 r2 and c3 r2. No loops: every corridor and room but W and L is a dead end.
# Corridors and doorways are one cell (15 cm) wide: a centred rover (5.5 cm) is 4.75 cm from
# each wall and reads IR 0.37 on both sides. Lights sit at cell centres (7.5 cm from the walls).
name: fb-family-2

walls:  # [x1, y1, x2, y2]; the outer frame first
  - [0.0, 0.0, 0.9, 0.0]
  - [0.9, 0.0, 0.9, 0.75]
  - [0.9, 0.75, 0.0, 0.75]
  - [0.0, 0.75, 0.0, 0.0]
  - [0.15, 0.15, 0.6, 0.15]
  - [0.75, 0.15, 0.9, 0.15]
  - [0.3, 0.3, 0.6, 0.3]
  - [0.15, 0.45, 0.45, 0.45]
  - [0.6, 0.45, 0.9, 0.45]
  - [0.3, 0.6, 0.45, 0.6]
  - [0.6, 0.6, 0.75, 0.6]
  - [0.15, 0.45, 0.15, 0.75]
  - [0.3, 0.15, 0.3, 0.3]
  - [0.3, 0.6, 0.3, 0.75]
  - [0.45, 0.45, 0.45, 0.6]
  - [0.6, 0.15, 0.6, 0.6]
  - [0.75, 0.15, 0.75, 0.6]

start: {x: 0.825, y: 0.075, theta: 3.141592653589793}  # bottom-right corner, facing left

episode:
  step_duration: 5.0   # s (Table 1: simulation time step)
  max_steps: 200       # 1000 s of Table 1 at 5 s a step
  light_reward: 50.0   # H of F2 (eq. 2)

tasks:  # source: lights all on, any order; target: a hidden trail, lit one at a time in order
  source:
    kind: source
    description: "all 13 lights on: every corridor and room has at least one"
    lights:
      - [0.675, 0.075]  # cell c4 r0
      - [0.525, 0.075]  # cell c3 r0
      - [0.225, 0.075]  # cell c1 r0
      - [0.075, 0.075]  # cell c0 r0
      - [0.675, 0.225]  # cell c4 r1
      - [0.075, 0.225]  # cell c0 r1
      - [0.225, 0.375]  # cell c1 r2
      - [0.075, 0.525]  # cell c0 r3
      - [0.375, 0.375]  # cell c2 r2
      - [0.525, 0.375]  # cell c3 r2
      - [0.525, 0.525]  # cell c3 r3
      - [0.675, 0.675]  # cell c4 r4
      - [0.825, 0.675]  # cell c5 r4
  T1:
    kind: target
    description: "to the end of the niche, west along the bottom corridor, through the large room's bottom door to its top right, up into the top-left narrow room"
    trail:
      - [0.675, 0.375]  # cell c4 r2
      - [0.225, 0.075]  # cell c1 r0
      - [0.225, 0.375]  # cell c1 r2
      - [0.075, 0.675]  # cell c0 r4
  T2:
    kind: target
    description: "to the end of the niche, west along the bottom corridor, across the large room and east to the end of the middle corridor, back into the large room"
    trail:
      - [0.675, 0.375]  # cell c4 r2
      - [0.225, 0.075]  # cell c1 r0
      - [0.525, 0.375]  # cell c3 r2
      - [0.075, 0.225]  # cell c0 r1
  T3:
    kind: target
    description: "to the end of the niche, into the large room from the bottom corridor, east along the middle corridor, up the connector, west to the dead end of the top corridor"
    trail:
      - [0.675, 0.375]  # cell c4 r2
      - [0.075, 0.225]  # cell c0 r1
      - [0.525, 0.375]  # cell c3 r2
      - [0.375, 0.675]  # cell c2 r4
  T4:
    kind: target
    description: "west along the bottom corridor, through the large room into the top-left narrow room, back and east along the middle corridor, up the connector, east along the top corridor"
    trail:
      - [0.525, 0.075]  # cell c3 r0
      - [0.075, 0.525]  # cell c0 r3
      - [0.525, 0.525]  # cell c3 r3
      - [0.675, 0.675]  # cell c4 r4
  T5:
    kind: target
    description: "west along the bottom corridor, across the large room, east along the middle corridor, up the connector, east along the top corridor, inside the right-top narrow room"
    trail:
      - [0.525, 0.075]  # cell c3 r0
      - [0.225, 0.375]  # cell c1 r2
      - [0.525, 0.525]  # cell c3 r3
      - [0.825, 0.525]  # cell c5 r3
  T6:
    kind: target
    description: "to the end of the niche, west along the bottom corridor and through the large room into the top-left narrow room, back across the large room, east along the middle corridor, up into the connector"
    trail:
      - [0.675, 0.375]  # cell c4 r2
      - [0.075, 0.525]  # cell c0 r3
      - [0.225, 0.375]  # cell c1 r2
      - [0.525, 0.525]  # cell c3 r3
