name: fb-maze-v2
walls:
  - [0.0, 0.0, 1.28, 0.0]
  - [0.0, 0.16, 0.16, 0.16]
  - [0.32, 0.16, 0.8, 0.16]
  - [0.96, 0.16, 1.12, 0.16]
  - [0.32, 0.48, 0.64, 0.48]
  - [0.8, 0.48, 1.12, 0.48]
  - [0.0, 0.64, 0.48, 0.64]
  - [0.64, 0.64, 1.28, 0.64]
  - [0.16, 0.8, 0.48, 0.8]
  - [0.64, 0.8, 1.12, 0.8]
  - [0.0, 0.96, 1.28, 0.96]
  - [0.0, 0.0, 0.0, 0.96]
  - [0.16, 0.64, 0.16, 0.8]
  - [0.32, 0.16, 0.32, 0.48]
  - [0.48, 0.64, 0.48, 0.8]
  - [0.64, 0.16, 0.64, 0.48]
  - [0.64, 0.64, 0.64, 0.8]
  - [0.96, 0.16, 0.96, 0.48]
  - [1.12, 0.16, 1.12, 0.48]
  - [1.12, 0.64, 1.12, 0.8]
  - [1.28, 0.0, 1.28, 0.96]
start: {x: 1.2, y: 0.08, theta: 3.141592653589793}
episode: {step_duration: 5.0, max_steps: 200, light_reward: 50.0}
tasks:
  source:
    kind: source
    description: "all 13 lights on, covering every corridor and room"
    lights:
      - [0.88, 0.08]  # cell (5, 0)
      - [0.4, 0.08]  # cell (2, 0)
      - [1.2, 0.4]  # cell (7, 2)
      - [0.88, 0.56]  # cell (5, 3)
      - [0.4, 0.56]  # cell (2, 3)
      - [0.56, 0.72]  # cell (3, 4)
      - [0.88, 0.88]  # cell (5, 5)
      - [0.4, 0.88]  # cell (2, 5)
      - [0.08, 0.72]  # cell (0, 4)
      - [1.2, 0.72]  # cell (7, 4)
      - [0.08, 0.24]  # cell (0, 1)
      - [0.24, 0.56]  # cell (1, 3)
      - [0.72, 0.4]  # cell (4, 2)
  T1:
    kind: target
    description: "up the right corridor, the middle corridor, the connector and the top corridor into the top-left narrow room"
    trail:
      - [1.2, 0.4]  # cell (7, 2)
      - [0.88, 0.56]  # cell (5, 3)
      - [0.4, 0.88]  # cell (2, 5)
      - [0.08, 0.72]  # cell (0, 4)
  T2:
    kind: target
    description: "to the far end of the bottom corridor, back through the doorway into the large room"
    trail:
      - [0.72, 0.08]  # cell (4, 0)
      - [0.08, 0.08]  # cell (0, 0)
      - [0.08, 0.24]  # cell (0, 1)
      - [0.08, 0.56]  # cell (0, 3)
  T3:
    kind: target
    description: "up the right corridor, into the central room from the top, out at its bottom"
    trail:
      - [1.2, 0.4]  # cell (7, 2)
      - [0.88, 0.56]  # cell (5, 3)
      - [0.88, 0.24]  # cell (5, 1)
      - [0.56, 0.08]  # cell (3, 0)
  T4:
    kind: target
    description: "along the bottom corridor, through the large room, the middle corridor, into the top corridor"
    trail:
      - [0.56, 0.08]  # cell (3, 0)
      - [0.24, 0.24]  # cell (1, 1)
      - [0.72, 0.56]  # cell (4, 3)
      - [0.72, 0.88]  # cell (4, 5)
  T5:
    kind: target
    description: "up the right corridor, the middle corridor, the connector and the top corridor into the top-right narrow room"
    trail:
      - [1.2, 0.56]  # cell (7, 3)
      - [0.72, 0.56]  # cell (4, 3)
      - [0.56, 0.88]  # cell (3, 5)
      - [1.2, 0.72]  # cell (7, 4)
  T6:
    kind: target
    description: "the loop: up the right corridor, the middle corridor, through the large room, back along the bottom corridor"
    trail:
      - [1.2, 0.4]  # cell (7, 2)
      - [0.4, 0.56]  # cell (2, 3)
      - [0.24, 0.24]  # cell (1, 1)
      - [0.88, 0.08]  # cell (5, 0)
