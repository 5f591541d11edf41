# A task family made by the generator (fb_sim.families):
#   families generate --trails 30 --seed 1 ...
# An arena file (fb_sim.arena.load_arena): walls, start and episode of the base arena fb-family-1,
# the source task, and the generated target trails. `generator` records the seed, the settings
# and every trail's acceptance verdicts; re-verify with `families check FILE`.
# Do not edit by hand: the file is the family's identity (its sha256 is recorded with every run).
name: fb-family-1-generated-seed1
walls:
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
start:
  x: 1.125
  y: 0.075
  theta: 3.141592653589793
episode:
  step_duration: 5.0
  max_steps: 200
  light_reward: 50.0
tasks:
  source:
    kind: source
    description: 13 lights on (the source task of fb-family-1)
    lights:
    - [0.975, 0.075]
    - [0.525, 0.075]
    - [0.075, 0.075]
    - [0.825, 0.375]
    - [0.675, 0.525]
    - [0.375, 0.525]
    - [0.525, 0.675]
    - [0.825, 0.825]
    - [0.225, 0.825]
    - [0.075, 0.675]
    - [1.125, 0.675]
    - [0.075, 0.375]
    - [0.225, 0.225]
  source-sparse:
    kind: source
    description: 5 lights on (a further generated source layout)
    lights:
    - [0.225, 0.375]
    - [0.525, 0.675]
    - [0.825, 0.225]
    - [0.975, 0.825]
    - [0.375, 0.075]
  G01:
    kind: target
    description: 'generated trail (seed 1, attempt 951): shortest free route 1.74 m'
    trail:
    - [0.825, 0.225]
    - [0.675, 0.075]
    - [0.375, 0.525]
    - [0.525, 0.825]
  G02:
    kind: target
    description: 'generated trail (seed 1, attempt 1156): shortest free route 1.76 m'
    trail:
    - [0.825, 0.375]
    - [0.375, 0.525]
    - [0.225, 0.375]
    - [0.675, 0.525]
  G03:
    kind: target
    description: 'generated trail (seed 1, attempt 1622): shortest free route 1.63 m'
    trail:
    - [0.675, 0.525]
    - [0.525, 0.675]
    - [0.375, 0.525]
    - [0.075, 0.225]
  G04:
    kind: target
    description: 'generated trail (seed 1, attempt 2408): shortest free route 1.56 m'
    trail:
    - [0.825, 0.225]
    - [0.525, 0.675]
    - [0.375, 0.825]
    - [0.525, 0.525]
  G05:
    kind: target
    description: 'generated trail (seed 1, attempt 2416): shortest free route 1.82 m'
    trail:
    - [0.825, 0.225]
    - [0.525, 0.525]
    - [0.375, 0.825]
    - [0.225, 0.525]
  G06:
    kind: target
    description: 'generated trail (seed 1, attempt 3369): shortest free route 1.57 m'
    trail:
    - [0.825, 0.225]
    - [1.125, 0.075]
    - [0.825, 0.375]
    - [0.525, 0.525]
  G07:
    kind: target
    description: 'generated trail (seed 1, attempt 4516): shortest free route 1.22 m'
    trail:
    - [0.825, 0.375]
    - [0.675, 0.525]
    - [0.525, 0.675]
    - [0.375, 0.825]
  G08:
    kind: target
    description: 'generated trail (seed 1, attempt 4570): shortest free route 1.62 m'
    trail:
    - [0.825, 0.225]
    - [0.675, 0.075]
    - [0.375, 0.525]
    - [0.225, 0.375]
  G09:
    kind: target
    description: 'generated trail (seed 1, attempt 6123): shortest free route 1.65 m'
    trail:
    - [0.825, 0.225]
    - [0.525, 0.525]
    - [0.225, 0.225]
    - [0.375, 0.075]
  G10:
    kind: target
    description: 'generated trail (seed 1, attempt 6331): shortest free route 1.91 m'
    trail:
    - [0.825, 0.375]
    - [0.675, 0.525]
    - [0.225, 0.375]
    - [0.825, 0.525]
  G11:
    kind: target
    description: 'generated trail (seed 1, attempt 8029): shortest free route 1.94 m'
    trail:
    - [0.825, 0.225]
    - [0.675, 0.075]
    - [0.075, 0.225]
    - [0.675, 0.525]
  G12:
    kind: target
    description: 'generated trail (seed 1, attempt 8929): shortest free route 1.81 m'
    trail:
    - [0.825, 0.375]
    - [0.675, 0.075]
    - [0.825, 0.225]
    - [0.525, 0.825]
  G13:
    kind: target
    description: 'generated trail (seed 1, attempt 8997): shortest free route 1.92 m'
    trail:
    - [0.825, 0.225]
    - [0.675, 0.075]
    - [0.675, 0.525]
    - [0.225, 0.075]
  G14:
    kind: target
    description: 'generated trail (seed 1, attempt 9193): shortest free route 1.89 m'
    trail:
    - [0.525, 0.525]
    - [0.825, 0.375]
    - [0.675, 0.525]
    - [0.375, 0.825]
  G15:
    kind: target
    description: 'generated trail (seed 1, attempt 9298): shortest free route 1.76 m'
    trail:
    - [0.825, 0.375]
    - [0.525, 0.675]
    - [0.075, 0.675]
    - [0.225, 0.825]
  G16:
    kind: target
    description: 'generated trail (seed 1, attempt 9607): shortest free route 1.31 m'
    trail:
    - [0.825, 0.225]
    - [0.675, 0.525]
    - [0.825, 0.375]
    - [0.675, 0.075]
  G17:
    kind: target
    description: 'generated trail (seed 1, attempt 9757): shortest free route 1.83 m'
    trail:
    - [0.825, 0.225]
    - [0.675, 0.075]
    - [0.375, 0.525]
    - [0.675, 0.825]
  G18:
    kind: target
    description: 'generated trail (seed 1, attempt 10174): shortest free route 1.60 m'
    trail:
    - [0.825, 0.375]
    - [0.525, 0.675]
    - [0.675, 0.825]
    - [0.675, 0.525]
  G19:
    kind: target
    description: 'generated trail (seed 1, attempt 10318): shortest free route 1.91 m'
    trail:
    - [0.825, 0.525]
    - [0.225, 0.375]
    - [0.375, 0.525]
    - [0.075, 0.225]
  G20:
    kind: target
    description: 'generated trail (seed 1, attempt 10847): shortest free route 1.84 m'
    trail:
    - [0.675, 0.525]
    - [0.825, 0.375]
    - [0.525, 0.075]
    - [0.225, 0.225]
  G21:
    kind: target
    description: 'generated trail (seed 1, attempt 12923): shortest free route 1.95 m'
    trail:
    - [0.825, 0.225]
    - [0.525, 0.525]
    - [0.225, 0.375]
    - [0.675, 0.075]
  G22:
    kind: target
    description: 'generated trail (seed 1, attempt 13165): shortest free route 1.76 m'
    trail:
    - [0.825, 0.225]
    - [0.675, 0.525]
    - [0.825, 0.375]
    - [0.225, 0.075]
  G23:
    kind: target
    description: 'generated trail (seed 1, attempt 13495): shortest free route 1.95 m'
    trail:
    - [0.525, 0.675]
    - [0.375, 0.525]
    - [0.375, 0.075]
    - [0.225, 0.225]
  G24:
    kind: target
    description: 'generated trail (seed 1, attempt 13984): shortest free route 1.91 m'
    trail:
    - [0.825, 0.375]
    - [0.225, 0.375]
    - [0.525, 0.675]
    - [0.675, 0.825]
  G25:
    kind: target
    description: 'generated trail (seed 1, attempt 13987): shortest free route 1.87 m'
    trail:
    - [0.825, 0.525]
    - [0.525, 0.675]
    - [0.675, 0.525]
    - [0.225, 0.225]
  G26:
    kind: target
    description: 'generated trail (seed 1, attempt 15816): shortest free route 1.87 m'
    trail:
    - [0.825, 0.225]
    - [0.375, 0.525]
    - [0.825, 0.375]
    - [0.525, 0.525]
  G27:
    kind: target
    description: 'generated trail (seed 1, attempt 15895): shortest free route 1.93 m'
    trail:
    - [0.825, 0.525]
    - [0.375, 0.825]
    - [0.525, 0.675]
    - [0.225, 0.375]
  G28:
    kind: target
    description: 'generated trail (seed 1, attempt 16609): shortest free route 1.63 m'
    trail:
    - [0.825, 0.375]
    - [0.375, 0.525]
    - [0.525, 0.675]
    - [0.825, 0.825]
  G29:
    kind: target
    description: 'generated trail (seed 1, attempt 17171): shortest free route 2.00 m'
    trail:
    - [0.825, 0.225]
    - [1.125, 0.075]
    - [0.825, 0.525]
    - [0.225, 0.375]
  G30:
    kind: target
    description: 'generated trail (seed 1, attempt 18118): shortest free route 1.92 m'
    trail:
    - [0.825, 0.225]
    - [0.675, 0.525]
    - [0.525, 0.075]
    - [0.825, 0.375]
generator:
  seed: 1
  base_arena:
    name: fb-family-1
    file: arena.yaml
    sha256: bb1ab7be62d9904973ee5aa3f7bbb4ee4f742bd1049a7654ad10d6b49c4a448f
  source_layout: base arena
  settings:
    light_spacing: 0.15
    light_offset: 0.075
    min_wall_clearance: 0.07
    hidden_from_start: true
    max_route_share: 0.4
    min_route_m: 0.6
    genomes: 10000
    threshold: 0.0002
    coverage_radius: 0.3
    grid_step: 0.01
    max_attempts: 40000
  attempts: 18118
  attempts_per_trail: 603.933
  rejections:
    duplicate: 535
    distinct: 2112
    route_long: 15362
    feasibility: 79
  bootstrap_genomes: task_rng(seed, trail name) of fb_sim.acceptance
  trails:
    G01:
      attempt: 951
      route_length_m: 1.7423
      acceptance:
        bootstrap:
          passed: true
          genomes: 10000
          at_least_counts: [76, 5, 0, 0]
          fraction: 0.0
          threshold: 0.0002
        feasibility:
          passed: true
          controller_finished: true
          controller_lights: 4
          controller_time: 0.685
          controller_plan: [right, left, right, left]
          plans_finishing: 16
          plans_tried: 16
          unreachable_lights: []
          route_length_m: 1.7423
          episode_reach_m: 5.0
        coverage:
          passed: true
          radius_m: 0.3
          max_distance_m: 0.2348
          farthest_point: [0.755, 0.115]
          route_share_beyond_radius: 0.0
    G02:
      attempt: 1156
      route_length_m: 1.7615
      acceptance:
        bootstrap:
          passed: true
          genomes: 10000
          at_least_counts: [26, 2, 0, 0]
          fraction: 0.0
          threshold: 0.0002
        feasibility:
          passed: true
          controller_finished: true
          controller_lights: 4
          controller_time: 0.745
          controller_plan: [right, left, right, right]
          plans_finishing: 8
          plans_tried: 16
          unreachable_lights: []
          route_length_m: 1.7615
          episode_reach_m: 5.0
        coverage:
          passed: true
          radius_m: 0.3
          max_distance_m: 0.1872
          farthest_point: [0.865, 0.195]
          route_share_beyond_radius: 0.0
    G03:
      attempt: 1622
      route_length_m: 1.6258
      acceptance:
        bootstrap:
          passed: true
          genomes: 10000
          at_least_counts: [3, 0, 0, 0]
          fraction: 0.0
          threshold: 0.0002
        feasibility:
          passed: true
          controller_finished: true
          controller_lights: 4
          controller_time: 0.81
          controller_plan: [right, left, left, left]
          plans_finishing: 4
          plans_tried: 16
          unreachable_lights: []
          route_length_m: 1.6258
          episode_reach_m: 5.0
        coverage:
          passed: true
          radius_m: 0.3
          max_distance_m: 0.1872
          farthest_point: [0.865, 0.195]
          route_share_beyond_radius: 0.0
    G04:
      attempt: 2408
      route_length_m: 1.5554
      acceptance:
        bootstrap:
          passed: true
          genomes: 10000
          at_least_counts: [56, 3, 0, 0]
          fraction: 0.0
          threshold: 0.0002
        feasibility:
          passed: true
          controller_finished: true
          controller_lights: 4
          controller_time: 0.935
          controller_plan: [right, right, right, right]
          plans_finishing: 6
          plans_tried: 16
          unreachable_lights: []
          route_length_m: 1.5554
          episode_reach_m: 5.0
        coverage:
          passed: true
          radius_m: 0.3
          max_distance_m: 0.1896
          farthest_point: [0.415, 0.815]
          route_share_beyond_radius: 0.0
    G05:
      attempt: 2416
      route_length_m: 1.8164
      acceptance:
        bootstrap:
          passed: true
          genomes: 10000
          at_least_counts: [63, 6, 0, 0]
          fraction: 0.0
          threshold: 0.0002
        feasibility:
          passed: true
          controller_finished: true
          controller_lights: 4
          controller_time: 0.99
          controller_plan: [right, right, right, right]
          plans_finishing: 1
          plans_tried: 16
          unreachable_lights: []
          route_length_m: 1.8164
          episode_reach_m: 5.0
        coverage:
          passed: true
          radius_m: 0.3
          max_distance_m: 0.1896
          farthest_point: [0.415, 0.815]
          route_share_beyond_radius: 0.0
    G06:
      attempt: 3369
      route_length_m: 1.5715
      acceptance:
        bootstrap:
          passed: true
          genomes: 10000
          at_least_counts: [68, 0, 0, 0]
          fraction: 0.0
          threshold: 0.0002
        feasibility:
          passed: true
          controller_finished: true
          controller_lights: 4
          controller_time: 0.78
          controller_plan: [right, left, left, left]
          plans_finishing: 4
          plans_tried: 16
          unreachable_lights: []
          route_length_m: 1.5715
          episode_reach_m: 5.0
        coverage:
          passed: true
          radius_m: 0.3
          max_distance_m: 0.1896
          farthest_point: [0.835, 0.185]
          route_share_beyond_radius: 0.0
    G07:
      attempt: 4516
      route_length_m: 1.2181
      acceptance:
        bootstrap:
          passed: true
          genomes: 10000
          at_least_counts: [18, 3, 2, 0]
          fraction: 0.0002
          threshold: 0.0002
        feasibility:
          passed: true
          controller_finished: true
          controller_lights: 4
          controller_time: 0.455
          controller_plan: [right, right, right, right]
          plans_finishing: 15
          plans_tried: 16
          unreachable_lights: []
          route_length_m: 1.2181
          episode_reach_m: 5.0
        coverage:
          passed: true
          radius_m: 0.3
          max_distance_m: 0.1872
          farthest_point: [0.865, 0.195]
          route_share_beyond_radius: 0.0
    G08:
      attempt: 4570
      route_length_m: 1.624
      acceptance:
        bootstrap:
          passed: true
          genomes: 10000
          at_least_counts: [66, 2, 0, 0]
          fraction: 0.0
          threshold: 0.0002
        feasibility:
          passed: true
          controller_finished: true
          controller_lights: 4
          controller_time: 0.695
          controller_plan: [right, left, right, right]
          plans_finishing: 14
          plans_tried: 16
          unreachable_lights: []
          route_length_m: 1.624
          episode_reach_m: 5.0
        coverage:
          passed: true
          radius_m: 0.3
          max_distance_m: 0.2348
          farthest_point: [0.755, 0.115]
          route_share_beyond_radius: 0.0
    G09:
      attempt: 6123
      route_length_m: 1.6515
      acceptance:
        bootstrap:
          passed: true
          genomes: 10000
          at_least_counts: [65, 2, 1, 0]
          fraction: 0.0001
          threshold: 0.0002
        feasibility:
          passed: true
          controller_finished: true
          controller_lights: 4
          controller_time: 0.585
          controller_plan: [right, left, left, right]
          plans_finishing: 14
          plans_tried: 16
          unreachable_lights: []
          route_length_m: 1.6515
          episode_reach_m: 5.0
        coverage:
          passed: true
          radius_m: 0.3
          max_distance_m: 0.1872
          farthest_point: [0.265, 0.405]
          route_share_beyond_radius: 0.0
    G10:
      attempt: 6331
      route_length_m: 1.9115
      acceptance:
        bootstrap:
          passed: true
          genomes: 10000
          at_least_counts: [16, 8, 0, 0]
          fraction: 0.0
          threshold: 0.0002
        feasibility:
          passed: true
          controller_finished: true
          controller_lights: 4
          controller_time: 0.76
          controller_plan: [right, right, left, left]
          plans_finishing: 6
          plans_tried: 16
          unreachable_lights: []
          route_length_m: 1.9115
          episode_reach_m: 5.0
        coverage:
          passed: true
          radius_m: 0.3
          max_distance_m: 0.1872
          farthest_point: [0.865, 0.195]
          route_share_beyond_radius: 0.0
    G11:
      attempt: 8029
      route_length_m: 1.9361
      acceptance:
        bootstrap:
          passed: true
          genomes: 10000
          at_least_counts: [78, 3, 0, 0]
          fraction: 0.0
          threshold: 0.0002
        feasibility:
          passed: true
          controller_finished: true
          controller_lights: 4
          controller_time: 0.76
          controller_plan: [right, left, left, left]
          plans_finishing: 1
          plans_tried: 16
          unreachable_lights: []
          route_length_m: 1.9361
          episode_reach_m: 5.0
        coverage:
          passed: true
          radius_m: 0.3
          max_distance_m: 0.2348
          farthest_point: [0.755, 0.115]
          route_share_beyond_radius: 0.0
    G12:
      attempt: 8929
      route_length_m: 1.8071
      acceptance:
        bootstrap:
          passed: true
          genomes: 10000
          at_least_counts: [17, 0, 0, 0]
          fraction: 0.0
          threshold: 0.0002
        feasibility:
          passed: true
          controller_finished: true
          controller_lights: 4
          controller_time: 0.96
          controller_plan: [right, left, right, right]
          plans_finishing: 5
          plans_tried: 16
          unreachable_lights: []
          route_length_m: 1.8071
          episode_reach_m: 5.0
        coverage:
          passed: true
          radius_m: 0.3
          max_distance_m: 0.2348
          farthest_point: [0.755, 0.115]
          route_share_beyond_radius: 0.0
    G13:
      attempt: 8997
      route_length_m: 1.924
      acceptance:
        bootstrap:
          passed: true
          genomes: 10000
          at_least_counts: [73, 3, 0, 0]
          fraction: 0.0
          threshold: 0.0002
        feasibility:
          passed: true
          controller_finished: true
          controller_lights: 4
          controller_time: 0.93
          controller_plan: [left, left, right, right]
          plans_finishing: 3
          plans_tried: 16
          unreachable_lights: []
          route_length_m: 1.924
          episode_reach_m: 5.0
        coverage:
          passed: true
          radius_m: 0.3
          max_distance_m: 0.2348
          farthest_point: [0.755, 0.115]
          route_share_beyond_radius: 0.0
    G14:
      attempt: 9193
      route_length_m: 1.8927
      acceptance:
        bootstrap:
          passed: true
          genomes: 10000
          at_least_counts: [1, 0, 0, 0]
          fraction: 0.0
          threshold: 0.0002
        feasibility:
          passed: true
          controller_finished: true
          controller_lights: 4
          controller_time: 0.875
          controller_plan: [right, left, right, right]
          plans_finishing: 2
          plans_tried: 16
          unreachable_lights: []
          route_length_m: 1.8927
          episode_reach_m: 5.0
        coverage:
          passed: true
          radius_m: 0.3
          max_distance_m: 0.1872
          farthest_point: [0.865, 0.195]
          route_share_beyond_radius: 0.0
    G15:
      attempt: 9298
      route_length_m: 1.7578
      acceptance:
        bootstrap:
          passed: true
          genomes: 10000
          at_least_counts: [25, 3, 0, 0]
          fraction: 0.0
          threshold: 0.0002
        feasibility:
          passed: true
          controller_finished: true
          controller_lights: 4
          controller_time: 0.64
          controller_plan: [left, left, left, right]
          plans_finishing: 8
          plans_tried: 16
          unreachable_lights: []
          route_length_m: 1.7578
          episode_reach_m: 5.0
        coverage:
          passed: true
          radius_m: 0.3
          max_distance_m: 0.1872
          farthest_point: [0.405, 0.785]
          route_share_beyond_radius: 0.0
    G16:
      attempt: 9607
      route_length_m: 1.3115
      acceptance:
        bootstrap:
          passed: true
          genomes: 10000
          at_least_counts: [67, 6, 1, 0]
          fraction: 0.0001
          threshold: 0.0002
        feasibility:
          passed: true
          controller_finished: true
          controller_lights: 4
          controller_time: 0.575
          controller_plan: [right, left, right, left]
          plans_finishing: 12
          plans_tried: 16
          unreachable_lights: []
          route_length_m: 1.3115
          episode_reach_m: 5.0
        coverage:
          passed: true
          radius_m: 0.3
          max_distance_m: 0.2348
          farthest_point: [0.755, 0.115]
          route_share_beyond_radius: 0.0
    G17:
      attempt: 9757
      route_length_m: 1.8278
      acceptance:
        bootstrap:
          passed: true
          genomes: 10000
          at_least_counts: [54, 1, 0, 0]
          fraction: 0.0
          threshold: 0.0002
        feasibility:
          passed: true
          controller_finished: true
          controller_lights: 4
          controller_time: 0.785
          controller_plan: [right, right, right, left]
          plans_finishing: 7
          plans_tried: 16
          unreachable_lights: []
          route_length_m: 1.8278
          episode_reach_m: 5.0
        coverage:
          passed: true
          radius_m: 0.3
          max_distance_m: 0.2348
          farthest_point: [0.755, 0.115]
          route_share_beyond_radius: 0.0
    G18:
      attempt: 10174
      route_length_m: 1.5995
      acceptance:
        bootstrap:
          passed: true
          genomes: 10000
          at_least_counts: [16, 2, 2, 0]
          fraction: 0.0002
          threshold: 0.0002
        feasibility:
          passed: true
          controller_finished: true
          controller_lights: 4
          controller_time: 0.975
          controller_plan: [right, left, right, left]
          plans_finishing: 3
          plans_tried: 16
          unreachable_lights: []
          route_length_m: 1.5995
          episode_reach_m: 5.0
        coverage:
          passed: true
          radius_m: 0.3
          max_distance_m: 0.1896
          farthest_point: [0.635, 0.815]
          route_share_beyond_radius: 0.0
    G19:
      attempt: 10318
      route_length_m: 1.9112
      acceptance:
        bootstrap:
          passed: true
          genomes: 10000
          at_least_counts: [15, 0, 0, 0]
          fraction: 0.0
          threshold: 0.0002
        feasibility:
          passed: true
          controller_finished: true
          controller_lights: 4
          controller_time: 0.88
          controller_plan: [right, left, left, left]
          plans_finishing: 3
          plans_tried: 16
          unreachable_lights: []
          route_length_m: 1.9112
          episode_reach_m: 5.0
        coverage:
          passed: true
          radius_m: 0.3
          max_distance_m: 0.1872
          farthest_point: [0.865, 0.195]
          route_share_beyond_radius: 0.0
    G20:
      attempt: 10847
      route_length_m: 1.8388
      acceptance:
        bootstrap:
          passed: true
          genomes: 10000
          at_least_counts: [6, 0, 0, 0]
          fraction: 0.0
          threshold: 0.0002
        feasibility:
          passed: true
          controller_finished: true
          controller_lights: 4
          controller_time: 0.895
          controller_plan: [right, right, right, left]
          plans_finishing: 8
          plans_tried: 16
          unreachable_lights: []
          route_length_m: 1.8388
          episode_reach_m: 5.0
        coverage:
          passed: true
          radius_m: 0.3
          max_distance_m: 0.2348
          farthest_point: [0.755, 0.115]
          route_share_beyond_radius: 0.0
    G21:
      attempt: 12923
      route_length_m: 1.9515
      acceptance:
        bootstrap:
          passed: true
          genomes: 10000
          at_least_counts: [78, 3, 0, 0]
          fraction: 0.0
          threshold: 0.0002
        feasibility:
          passed: true
          controller_finished: true
          controller_lights: 4
          controller_time: 0.665
          controller_plan: [right, right, left, left]
          plans_finishing: 11
          plans_tried: 16
          unreachable_lights: []
          route_length_m: 1.9515
          episode_reach_m: 5.0
        coverage:
          passed: true
          radius_m: 0.3
          max_distance_m: 0.1872
          farthest_point: [0.345, 0.115]
          route_share_beyond_radius: 0.0
    G22:
      attempt: 13165
      route_length_m: 1.7615
      acceptance:
        bootstrap:
          passed: true
          genomes: 10000
          at_least_counts: [74, 10, 0, 0]
          fraction: 0.0
          threshold: 0.0002
        feasibility:
          passed: true
          controller_finished: true
          controller_lights: 4
          controller_time: 0.69
          controller_plan: [right, left, right, right]
          plans_finishing: 10
          plans_tried: 16
          unreachable_lights: []
          route_length_m: 1.7615
          episode_reach_m: 5.0
        coverage:
          passed: true
          radius_m: 0.3
          max_distance_m: 0.2348
          farthest_point: [0.755, 0.115]
          route_share_beyond_radius: 0.0
    G23:
      attempt: 13495
      route_length_m: 1.9534
      acceptance:
        bootstrap:
          passed: true
          genomes: 10000
          at_least_counts: [0, 0, 0, 0]
          fraction: 0.0
          threshold: 0.0002
        feasibility:
          passed: true
          controller_finished: true
          controller_lights: 4
          controller_time: 0.985
          controller_plan: [right, right, left, right]
          plans_finishing: 2
          plans_tried: 16
          unreachable_lights: []
          route_length_m: 1.9534
          episode_reach_m: 5.0
        coverage:
          passed: true
          radius_m: 0.3
          max_distance_m: 0.1896
          farthest_point: [0.335, 0.085]
          route_share_beyond_radius: 0.0
    G24:
      attempt: 13984
      route_length_m: 1.9078
      acceptance:
        bootstrap:
          passed: true
          genomes: 10000
          at_least_counts: [28, 1, 0, 0]
          fraction: 0.0
          threshold: 0.0002
        feasibility:
          passed: true
          controller_finished: true
          controller_lights: 4
          controller_time: 0.975
          controller_plan: [right, left, left, right]
          plans_finishing: 1
          plans_tried: 16
          unreachable_lights: []
          route_length_m: 1.9078
          episode_reach_m: 5.0
        coverage:
          passed: true
          radius_m: 0.3
          max_distance_m: 0.1872
          farthest_point: [0.865, 0.195]
          route_share_beyond_radius: 0.0
    G25:
      attempt: 13987
      route_length_m: 1.874
      acceptance:
        bootstrap:
          passed: true
          genomes: 10000
          at_least_counts: [14, 1, 0, 0]
          fraction: 0.0
          threshold: 0.0002
        feasibility:
          passed: true
          controller_finished: true
          controller_lights: 4
          controller_time: 0.88
          controller_plan: [left, right, right, right]
          plans_finishing: 3
          plans_tried: 16
          unreachable_lights: []
          route_length_m: 1.874
          episode_reach_m: 5.0
        coverage:
          passed: true
          radius_m: 0.3
          max_distance_m: 0.1872
          farthest_point: [0.265, 0.405]
          route_share_beyond_radius: 0.0
    G26:
      attempt: 15816
      route_length_m: 1.8715
      acceptance:
        bootstrap:
          passed: true
          genomes: 10000
          at_least_counts: [80, 2, 0, 0]
          fraction: 0.0
          threshold: 0.0002
        feasibility:
          passed: true
          controller_finished: true
          controller_lights: 4
          controller_time: 0.875
          controller_plan: [right, left, left, left]
          plans_finishing: 9
          plans_tried: 16
          unreachable_lights: []
          route_length_m: 1.8715
          episode_reach_m: 5.0
        coverage:
          passed: true
          radius_m: 0.3
          max_distance_m: 0.1865
          farthest_point: [0.845, 0.195]
          route_share_beyond_radius: 0.0
    G27:
      attempt: 15895
      route_length_m: 1.9268
      acceptance:
        bootstrap:
          passed: true
          genomes: 10000
          at_least_counts: [14, 0, 0, 0]
          fraction: 0.0
          threshold: 0.0002
        feasibility:
          passed: true
          controller_finished: true
          controller_lights: 4
          controller_time: 0.68
          controller_plan: [right, right, left, right]
          plans_finishing: 3
          plans_tried: 16
          unreachable_lights: []
          route_length_m: 1.9268
          episode_reach_m: 5.0
        coverage:
          passed: true
          radius_m: 0.3
          max_distance_m: 0.1896
          farthest_point: [0.415, 0.815]
          route_share_beyond_radius: 0.0
    G28:
      attempt: 16609
      route_length_m: 1.6281
      acceptance:
        bootstrap:
          passed: true
          genomes: 10000
          at_least_counts: [13, 1, 0, 0]
          fraction: 0.0
          threshold: 0.0002
        feasibility:
          passed: true
          controller_finished: true
          controller_lights: 4
          controller_time: 0.54
          controller_plan: [right, left, left, right]
          plans_finishing: 12
          plans_tried: 16
          unreachable_lights: []
          route_length_m: 1.6281
          episode_reach_m: 5.0
        coverage:
          passed: true
          radius_m: 0.3
          max_distance_m: 0.1872
          farthest_point: [0.865, 0.195]
          route_share_beyond_radius: 0.0
    G29:
      attempt: 17171
      route_length_m: 1.9991
      acceptance:
        bootstrap:
          passed: true
          genomes: 10000
          at_least_counts: [73, 0, 0, 0]
          fraction: 0.0
          threshold: 0.0002
        feasibility:
          passed: true
          controller_finished: true
          controller_lights: 4
          controller_time: 0.935
          controller_plan: [right, left, left, left]
          plans_finishing: 1
          plans_tried: 16
          unreachable_lights: []
          route_length_m: 1.9991
          episode_reach_m: 5.0
        coverage:
          passed: true
          radius_m: 0.3
          max_distance_m: 0.1896
          farthest_point: [0.835, 0.185]
          route_share_beyond_radius: 0.0
    G30:
      attempt: 18118
      route_length_m: 1.924
      acceptance:
        bootstrap:
          passed: true
          genomes: 10000
          at_least_counts: [71, 8, 0, 0]
          fraction: 0.0
          threshold: 0.0002
        feasibility:
          passed: true
          controller_finished: true
          controller_lights: 4
          controller_time: 0.805
          controller_plan: [right, left, left, left]
          plans_finishing: 6
          plans_tried: 16
          unreachable_lights: []
          route_length_m: 1.924
          episode_reach_m: 5.0
        coverage:
          passed: true
          radius_m: 0.3
          max_distance_m: 0.2348
          farthest_point: [0.755, 0.115]
          route_share_beyond_radius: 0.0
