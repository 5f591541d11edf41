# A task family made by the generator (fb_sim.families):
#   families generate --trails 30 --seed 1 ...
# An arena file (fb_sim.arena.load_arena): walls, start and episode of the base arena fb-family-2,
# the source task, and the generated target trails. `generator` records the seed, the settings
# and every trail's acceptance verdicts; re-verify with `families check FILE`.
# Do not edit by hand: the file is the family's identity (its sha256 is recorded with every run).
name: fb-family-2-generated-seed1
walls:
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
start:
  x: 0.825
  y: 0.075
  theta: 3.141592653589793
episode:
  step_duration: 5.0
  max_steps: 200
  light_reward: 50.0
tasks:
  source:
    kind: source
    description: 13 lights on (the source task of fb-family-2)
    lights:
    - [0.675, 0.075]
    - [0.525, 0.075]
    - [0.225, 0.075]
    - [0.075, 0.075]
    - [0.675, 0.225]
    - [0.075, 0.225]
    - [0.225, 0.375]
    - [0.075, 0.525]
    - [0.375, 0.375]
    - [0.525, 0.375]
    - [0.525, 0.525]
    - [0.675, 0.675]
    - [0.825, 0.675]
  G01:
    kind: target
    description: 'generated trail (seed 1, attempt 131): shortest free route 1.86 m'
    trail:
    - [0.075, 0.225]
    - [0.525, 0.375]
    - [0.675, 0.675]
    - [0.525, 0.525]
  G02:
    kind: target
    description: 'generated trail (seed 1, attempt 262): shortest free route 1.81 m'
    trail:
    - [0.675, 0.225]
    - [0.375, 0.075]
    - [0.525, 0.375]
    - [0.075, 0.225]
  G03:
    kind: target
    description: 'generated trail (seed 1, attempt 323): shortest free route 1.79 m'
    trail:
    - [0.225, 0.375]
    - [0.525, 0.525]
    - [0.375, 0.375]
    - [0.225, 0.225]
  G04:
    kind: target
    description: 'generated trail (seed 1, attempt 339): shortest free route 1.77 m'
    trail:
    - [0.675, 0.225]
    - [0.075, 0.525]
    - [0.375, 0.375]
    - [0.525, 0.525]
  G05:
    kind: target
    description: 'generated trail (seed 1, attempt 354): shortest free route 1.83 m'
    trail:
    - [0.675, 0.225]
    - [0.225, 0.075]
    - [0.075, 0.375]
    - [0.675, 0.675]
  G06:
    kind: target
    description: 'generated trail (seed 1, attempt 405): shortest free route 1.86 m'
    trail:
    - [0.075, 0.225]
    - [0.525, 0.375]
    - [0.225, 0.225]
    - [0.075, 0.075]
  G07:
    kind: target
    description: 'generated trail (seed 1, attempt 810): shortest free route 1.72 m'
    trail:
    - [0.675, 0.225]
    - [0.525, 0.075]
    - [0.075, 0.675]
    - [0.225, 0.375]
  G08:
    kind: target
    description: 'generated trail (seed 1, attempt 1208): shortest free route 1.97 m'
    trail:
    - [0.675, 0.225]
    - [0.225, 0.075]
    - [0.375, 0.675]
    - [0.525, 0.375]
  G09:
    kind: target
    description: 'generated trail (seed 1, attempt 1483): shortest free route 1.88 m'
    trail:
    - [0.675, 0.225]
    - [0.075, 0.075]
    - [0.525, 0.375]
    - [0.075, 0.225]
  G10:
    kind: target
    description: 'generated trail (seed 1, attempt 1653): shortest free route 1.72 m'
    trail:
    - [0.675, 0.225]
    - [0.225, 0.075]
    - [0.075, 0.675]
    - [0.225, 0.375]
  G11:
    kind: target
    description: 'generated trail (seed 1, attempt 1840): shortest free route 1.62 m'
    trail:
    - [0.675, 0.225]
    - [0.375, 0.075]
    - [0.525, 0.525]
    - [0.375, 0.375]
  G12:
    kind: target
    description: 'generated trail (seed 1, attempt 2389): shortest free route 1.89 m'
    trail:
    - [0.675, 0.225]
    - [0.225, 0.375]
    - [0.675, 0.675]
    - [0.525, 0.525]
  G13:
    kind: target
    description: 'generated trail (seed 1, attempt 2491): shortest free route 1.94 m'
    trail:
    - [0.675, 0.375]
    - [0.525, 0.075]
    - [0.375, 0.375]
    - [0.375, 0.675]
  G14:
    kind: target
    description: 'generated trail (seed 1, attempt 2928): shortest free route 1.94 m'
    trail:
    - [0.675, 0.225]
    - [0.075, 0.075]
    - [0.525, 0.375]
    - [0.825, 0.675]
  G15:
    kind: target
    description: 'generated trail (seed 1, attempt 3069): shortest free route 1.94 m'
    trail:
    - [0.675, 0.375]
    - [0.375, 0.075]
    - [0.225, 0.375]
    - [0.525, 0.675]
  G16:
    kind: target
    description: 'generated trail (seed 1, attempt 3164): shortest free route 1.99 m'
    trail:
    - [0.675, 0.375]
    - [0.375, 0.075]
    - [0.525, 0.375]
    - [0.225, 0.225]
  G17:
    kind: target
    description: 'generated trail (seed 1, attempt 3317): shortest free route 1.96 m'
    trail:
    - [0.675, 0.375]
    - [0.525, 0.075]
    - [0.075, 0.225]
    - [0.525, 0.675]
  G18:
    kind: target
    description: 'generated trail (seed 1, attempt 3415): shortest free route 1.88 m'
    trail:
    - [0.675, 0.225]
    - [0.225, 0.075]
    - [0.525, 0.375]
    - [0.825, 0.675]
  G19:
    kind: target
    description: 'generated trail (seed 1, attempt 3416): shortest free route 1.98 m'
    trail:
    - [0.675, 0.225]
    - [0.225, 0.075]
    - [0.075, 0.525]
    - [0.375, 0.675]
  G20:
    kind: target
    description: 'generated trail (seed 1, attempt 3795): shortest free route 1.70 m'
    trail:
    - [0.675, 0.225]
    - [0.225, 0.375]
    - [0.525, 0.525]
    - [0.675, 0.675]
  G21:
    kind: target
    description: 'generated trail (seed 1, attempt 4163): shortest free route 1.64 m'
    trail:
    - [0.675, 0.225]
    - [0.525, 0.075]
    - [0.375, 0.375]
    - [0.375, 0.675]
  G22:
    kind: target
    description: 'generated trail (seed 1, attempt 4242): shortest free route 1.62 m'
    trail:
    - [0.675, 0.225]
    - [0.225, 0.075]
    - [0.525, 0.525]
    - [0.375, 0.375]
  G23:
    kind: target
    description: 'generated trail (seed 1, attempt 4422): shortest free route 1.87 m'
    trail:
    - [0.675, 0.225]
    - [0.525, 0.075]
    - [0.075, 0.675]
    - [0.375, 0.375]
  G24:
    kind: target
    description: 'generated trail (seed 1, attempt 5076): shortest free route 1.97 m'
    trail:
    - [0.675, 0.225]
    - [0.825, 0.075]
    - [0.075, 0.525]
    - [0.525, 0.375]
  G25:
    kind: target
    description: 'generated trail (seed 1, attempt 5567): shortest free route 1.65 m'
    trail:
    - [0.675, 0.225]
    - [0.075, 0.075]
    - [0.375, 0.375]
    - [0.525, 0.675]
  G26:
    kind: target
    description: 'generated trail (seed 1, attempt 5725): shortest free route 1.89 m'
    trail:
    - [0.675, 0.225]
    - [0.075, 0.225]
    - [0.525, 0.375]
    - [0.075, 0.525]
  G27:
    kind: target
    description: 'generated trail (seed 1, attempt 5742): shortest free route 1.81 m'
    trail:
    - [0.675, 0.375]
    - [0.525, 0.075]
    - [0.075, 0.225]
    - [0.525, 0.525]
  G28:
    kind: target
    description: 'generated trail (seed 1, attempt 5929): shortest free route 1.38 m'
    trail:
    - [0.675, 0.225]
    - [0.525, 0.075]
    - [0.675, 0.375]
    - [0.225, 0.075]
  G29:
    kind: target
    description: 'generated trail (seed 1, attempt 5946): shortest free route 1.69 m'
    trail:
    - [0.675, 0.225]
    - [0.075, 0.075]
    - [0.525, 0.525]
    - [0.375, 0.375]
  G30:
    kind: target
    description: 'generated trail (seed 1, attempt 5951): shortest free route 1.92 m'
    trail:
    - [0.675, 0.225]
    - [0.075, 0.525]
    - [0.225, 0.375]
    - [0.525, 0.675]
generator:
  seed: 1
  base_arena:
    name: fb-family-2
    file: arena.yaml
    sha256: 6730ef4b2d1c61e22529d8bb42d891c75fb55e7825fd53bc2dd0a545759ed381
  source_layout: base arena
  settings:
    light_spacing: 0.15
    light_offset: 0.075
    min_wall_clearance: 0.07
    hidden_from_start: true
    max_route_share: 0.4
    min_route_m: 0.6
    genomes: 10000
    threshold: 0.0
    coverage_radius: 0.3
    grid_step: 0.01
    max_attempts: 40000
  attempts: 5951
  attempts_per_trail: 198.367
  rejections:
    duplicate: 251
    distinct: 941
    route_long: 4671
    feasibility: 55
    bootstrap: 3
  bootstrap_genomes: task_rng(seed, trail name) of fb_sim.acceptance
  trails:
    G01:
      attempt: 131
      route_length_m: 1.8647
      acceptance:
        bootstrap:
          passed: true
          genomes: 10000
          at_least_counts: [7, 0, 0, 0]
          fraction: 0.0
          threshold: 0.0
        feasibility:
          passed: true
          controller_finished: true
          controller_lights: 4
          controller_time: 0.92
          controller_plan: [left, right, right, left]
          plans_finishing: 2
          plans_tried: 16
          unreachable_lights: []
          route_length_m: 1.8647
          episode_reach_m: 5.0
        coverage:
          passed: true
          radius_m: 0.3
          max_distance_m: 0.15
          farthest_point: [0.825, 0.075]
          route_share_beyond_radius: 0.0
    G02:
      attempt: 262
      route_length_m: 1.8127
      acceptance:
        bootstrap:
          passed: true
          genomes: 10000
          at_least_counts: [249, 3, 0, 0]
          fraction: 0.0
          threshold: 0.0
        feasibility:
          passed: true
          controller_finished: true
          controller_lights: 4
          controller_time: 0.78
          controller_plan: [left, right, left, left]
          plans_finishing: 14
          plans_tried: 16
          unreachable_lights: []
          route_length_m: 1.8127
          episode_reach_m: 5.0
        coverage:
          passed: true
          radius_m: 0.3
          max_distance_m: 0.1524
          farthest_point: [0.375, 0.085]
          route_share_beyond_radius: 0.0
    G03:
      attempt: 323
      route_length_m: 1.793
      acceptance:
        bootstrap:
          passed: true
          genomes: 10000
          at_least_counts: [1, 0, 0, 0]
          fraction: 0.0
          threshold: 0.0
        feasibility:
          passed: true
          controller_finished: true
          controller_lights: 4
          controller_time: 0.675
          controller_plan: [left, right, right, right]
          plans_finishing: 6
          plans_tried: 16
          unreachable_lights: []
          route_length_m: 1.793
          episode_reach_m: 5.0
        coverage:
          passed: true
          radius_m: 0.3
          max_distance_m: 0.15
          farthest_point: [0.825, 0.075]
          route_share_beyond_radius: 0.0
    G04:
      attempt: 339
      route_length_m: 1.774
      acceptance:
        bootstrap:
          passed: true
          genomes: 10000
          at_least_counts: [251, 0, 0, 0]
          fraction: 0.0
          threshold: 0.0
        feasibility:
          passed: true
          controller_finished: true
          controller_lights: 4
          controller_time: 0.855
          controller_plan: [right, right, right, right]
          plans_finishing: 4
          plans_tried: 16
          unreachable_lights: []
          route_length_m: 1.774
          episode_reach_m: 5.0
        coverage:
          passed: true
          radius_m: 0.3
          max_distance_m: 0.1648
          farthest_point: [0.375, 0.115]
          route_share_beyond_radius: 0.0
    G05:
      attempt: 354
      route_length_m: 1.8295
      acceptance:
        bootstrap:
          passed: true
          genomes: 10000
          at_least_counts: [211, 1, 0, 0]
          fraction: 0.0
          threshold: 0.0
        feasibility:
          passed: true
          controller_finished: true
          controller_lights: 4
          controller_time: 0.92
          controller_plan: [right, right, right, left]
          plans_finishing: 8
          plans_tried: 16
          unreachable_lights: []
          route_length_m: 1.8295
          episode_reach_m: 5.0
        coverage:
          passed: true
          radius_m: 0.3
          max_distance_m: 0.1648
          farthest_point: [0.375, 0.115]
          route_share_beyond_radius: 0.0
    G06:
      attempt: 405
      route_length_m: 1.8647
      acceptance:
        bootstrap:
          passed: true
          genomes: 10000
          at_least_counts: [4, 0, 0, 0]
          fraction: 0.0
          threshold: 0.0
        feasibility:
          passed: true
          controller_finished: true
          controller_lights: 4
          controller_time: 0.745
          controller_plan: [left, right, left, right]
          plans_finishing: 2
          plans_tried: 16
          unreachable_lights: []
          route_length_m: 1.8647
          episode_reach_m: 5.0
        coverage:
          passed: true
          radius_m: 0.3
          max_distance_m: 0.15
          farthest_point: [0.825, 0.075]
          route_share_beyond_radius: 0.0
    G07:
      attempt: 810
      route_length_m: 1.7215
      acceptance:
        bootstrap:
          passed: true
          genomes: 10000
          at_least_counts: [204, 10, 0, 0]
          fraction: 0.0
          threshold: 0.0
        feasibility:
          passed: true
          controller_finished: true
          controller_lights: 4
          controller_time: 0.62
          controller_plan: [left, right, right, right]
          plans_finishing: 14
          plans_tried: 16
          unreachable_lights: []
          route_length_m: 1.7215
          episode_reach_m: 5.0
        coverage:
          passed: true
          radius_m: 0.3
          max_distance_m: 0.1524
          farthest_point: [0.375, 0.085]
          route_share_beyond_radius: 0.0
    G08:
      attempt: 1208
      route_length_m: 1.9741
      acceptance:
        bootstrap:
          passed: true
          genomes: 10000
          at_least_counts: [236, 4, 0, 0]
          fraction: 0.0
          threshold: 0.0
        feasibility:
          passed: true
          controller_finished: true
          controller_lights: 4
          controller_time: 0.985
          controller_plan: [left, right, right, left]
          plans_finishing: 1
          plans_tried: 16
          unreachable_lights: []
          route_length_m: 1.9741
          episode_reach_m: 5.0
        coverage:
          passed: true
          radius_m: 0.3
          max_distance_m: 0.2096
          farthest_point: [0.395, 0.665]
          route_share_beyond_radius: 0.0
    G09:
      attempt: 1483
      route_length_m: 1.8761
      acceptance:
        bootstrap:
          passed: true
          genomes: 10000
          at_least_counts: [184, 1, 0, 0]
          fraction: 0.0
          threshold: 0.0
        feasibility:
          passed: true
          controller_finished: true
          controller_lights: 4
          controller_time: 0.86
          controller_plan: [left, right, left, right]
          plans_finishing: 2
          plans_tried: 16
          unreachable_lights: []
          route_length_m: 1.8761
          episode_reach_m: 5.0
        coverage:
          passed: true
          radius_m: 0.3
          max_distance_m: 0.1648
          farthest_point: [0.375, 0.115]
          route_share_beyond_radius: 0.0
    G10:
      attempt: 1653
      route_length_m: 1.7215
      acceptance:
        bootstrap:
          passed: true
          genomes: 10000
          at_least_counts: [209, 3, 0, 0]
          fraction: 0.0
          threshold: 0.0
        feasibility:
          passed: true
          controller_finished: true
          controller_lights: 4
          controller_time: 0.755
          controller_plan: [left, right, right, right]
          plans_finishing: 8
          plans_tried: 16
          unreachable_lights: []
          route_length_m: 1.7215
          episode_reach_m: 5.0
        coverage:
          passed: true
          radius_m: 0.3
          max_distance_m: 0.1648
          farthest_point: [0.375, 0.115]
          route_share_beyond_radius: 0.0
    G11:
      attempt: 1840
      route_length_m: 1.6217
      acceptance:
        bootstrap:
          passed: true
          genomes: 10000
          at_least_counts: [232, 4, 0, 0]
          fraction: 0.0
          threshold: 0.0
        feasibility:
          passed: true
          controller_finished: true
          controller_lights: 4
          controller_time: 0.815
          controller_plan: [right, left, right, left]
          plans_finishing: 6
          plans_tried: 16
          unreachable_lights: []
          route_length_m: 1.6217
          episode_reach_m: 5.0
        coverage:
          passed: true
          radius_m: 0.3
          max_distance_m: 0.1524
          farthest_point: [0.375, 0.085]
          route_share_beyond_radius: 0.0
    G12:
      attempt: 2389
      route_length_m: 1.891
      acceptance:
        bootstrap:
          passed: true
          genomes: 10000
          at_least_counts: [223, 0, 0, 0]
          fraction: 0.0
          threshold: 0.0
        feasibility:
          passed: true
          controller_finished: true
          controller_lights: 4
          controller_time: 0.925
          controller_plan: [right, left, left, left]
          plans_finishing: 2
          plans_tried: 16
          unreachable_lights: []
          route_length_m: 1.891
          episode_reach_m: 5.0
        coverage:
          passed: true
          radius_m: 0.3
          max_distance_m: 0.1648
          farthest_point: [0.375, 0.115]
          route_share_beyond_radius: 0.0
    G13:
      attempt: 2491
      route_length_m: 1.9368
      acceptance:
        bootstrap:
          passed: true
          genomes: 10000
          at_least_counts: [33, 1, 0, 0]
          fraction: 0.0
          threshold: 0.0
        feasibility:
          passed: true
          controller_finished: true
          controller_lights: 4
          controller_time: 0.735
          controller_plan: [right, right, right, right]
          plans_finishing: 2
          plans_tried: 16
          unreachable_lights: []
          route_length_m: 1.9368
          episode_reach_m: 5.0
        coverage:
          passed: true
          radius_m: 0.3
          max_distance_m: 0.2096
          farthest_point: [0.395, 0.665]
          route_share_beyond_radius: 0.0
    G14:
      attempt: 2928
      route_length_m: 1.942
      acceptance:
        bootstrap:
          passed: true
          genomes: 10000
          at_least_counts: [224, 1, 0, 0]
          fraction: 0.0
          threshold: 0.0
        feasibility:
          passed: true
          controller_finished: true
          controller_lights: 4
          controller_time: 0.87
          controller_plan: [left, right, left, right]
          plans_finishing: 1
          plans_tried: 16
          unreachable_lights: []
          route_length_m: 1.942
          episode_reach_m: 5.0
        coverage:
          passed: true
          radius_m: 0.3
          max_distance_m: 0.1648
          farthest_point: [0.375, 0.115]
          route_share_beyond_radius: 0.0
    G15:
      attempt: 3069
      route_length_m: 1.943
      acceptance:
        bootstrap:
          passed: true
          genomes: 10000
          at_least_counts: [50, 5, 0, 0]
          fraction: 0.0
          threshold: 0.0
        feasibility:
          passed: true
          controller_finished: true
          controller_lights: 4
          controller_time: 0.645
          controller_plan: [right, left, left, left]
          plans_finishing: 8
          plans_tried: 16
          unreachable_lights: []
          route_length_m: 1.943
          episode_reach_m: 5.0
        coverage:
          passed: true
          radius_m: 0.3
          max_distance_m: 0.1524
          farthest_point: [0.375, 0.085]
          route_share_beyond_radius: 0.0
    G16:
      attempt: 3164
      route_length_m: 1.9861
      acceptance:
        bootstrap:
          passed: true
          genomes: 10000
          at_least_counts: [43, 1, 0, 0]
          fraction: 0.0
          threshold: 0.0
        feasibility:
          passed: true
          controller_finished: true
          controller_lights: 4
          controller_time: 0.81
          controller_plan: [right, left, right, left]
          plans_finishing: 8
          plans_tried: 16
          unreachable_lights: []
          route_length_m: 1.9861
          episode_reach_m: 5.0
        coverage:
          passed: true
          radius_m: 0.3
          max_distance_m: 0.1524
          farthest_point: [0.375, 0.085]
          route_share_beyond_radius: 0.0
    G17:
      attempt: 3317
      route_length_m: 1.9561
      acceptance:
        bootstrap:
          passed: true
          genomes: 10000
          at_least_counts: [42, 2, 0, 0]
          fraction: 0.0
          threshold: 0.0
        feasibility:
          passed: true
          controller_finished: true
          controller_lights: 4
          controller_time: 0.715
          controller_plan: [right, right, left, right]
          plans_finishing: 14
          plans_tried: 16
          unreachable_lights: []
          route_length_m: 1.9561
          episode_reach_m: 5.0
        coverage:
          passed: true
          radius_m: 0.3
          max_distance_m: 0.1524
          farthest_point: [0.375, 0.085]
          route_share_beyond_radius: 0.0
    G18:
      attempt: 3415
      route_length_m: 1.8785
      acceptance:
        bootstrap:
          passed: true
          genomes: 10000
          at_least_counts: [191, 1, 0, 0]
          fraction: 0.0
          threshold: 0.0
        feasibility:
          passed: true
          controller_finished: true
          controller_lights: 4
          controller_time: 0.79
          controller_plan: [left, right, right, right]
          plans_finishing: 8
          plans_tried: 16
          unreachable_lights: []
          route_length_m: 1.8785
          episode_reach_m: 5.0
        coverage:
          passed: true
          radius_m: 0.3
          max_distance_m: 0.1648
          farthest_point: [0.375, 0.115]
          route_share_beyond_radius: 0.0
    G19:
      attempt: 3416
      route_length_m: 1.9764
      acceptance:
        bootstrap:
          passed: true
          genomes: 10000
          at_least_counts: [218, 3, 0, 0]
          fraction: 0.0
          threshold: 0.0
        feasibility:
          passed: true
          controller_finished: true
          controller_lights: 4
          controller_time: 0.93
          controller_plan: [right, left, right, left]
          plans_finishing: 7
          plans_tried: 16
          unreachable_lights: []
          route_length_m: 1.9764
          episode_reach_m: 5.0
        coverage:
          passed: true
          radius_m: 0.3
          max_distance_m: 0.2096
          farthest_point: [0.395, 0.665]
          route_share_beyond_radius: 0.0
    G20:
      attempt: 3795
      route_length_m: 1.7037
      acceptance:
        bootstrap:
          passed: true
          genomes: 10000
          at_least_counts: [225, 0, 0, 0]
          fraction: 0.0
          threshold: 0.0
        feasibility:
          passed: true
          controller_finished: true
          controller_lights: 4
          controller_time: 0.86
          controller_plan: [left, left, left, left]
          plans_finishing: 6
          plans_tried: 16
          unreachable_lights: []
          route_length_m: 1.7037
          episode_reach_m: 5.0
        coverage:
          passed: true
          radius_m: 0.3
          max_distance_m: 0.1648
          farthest_point: [0.375, 0.115]
          route_share_beyond_radius: 0.0
    G21:
      attempt: 4163
      route_length_m: 1.6368
      acceptance:
        bootstrap:
          passed: true
          genomes: 10000
          at_least_counts: [211, 15, 0, 0]
          fraction: 0.0
          threshold: 0.0
        feasibility:
          passed: true
          controller_finished: true
          controller_lights: 4
          controller_time: 0.67
          controller_plan: [left, right, left, right]
          plans_finishing: 2
          plans_tried: 16
          unreachable_lights: []
          route_length_m: 1.6368
          episode_reach_m: 5.0
        coverage:
          passed: true
          radius_m: 0.3
          max_distance_m: 0.2096
          farthest_point: [0.395, 0.665]
          route_share_beyond_radius: 0.0
    G22:
      attempt: 4242
      route_length_m: 1.6217
      acceptance:
        bootstrap:
          passed: true
          genomes: 10000
          at_least_counts: [217, 1, 0, 0]
          fraction: 0.0
          threshold: 0.0
        feasibility:
          passed: true
          controller_finished: true
          controller_lights: 4
          controller_time: 0.86
          controller_plan: [left, right, right, left]
          plans_finishing: 6
          plans_tried: 16
          unreachable_lights: []
          route_length_m: 1.6217
          episode_reach_m: 5.0
        coverage:
          passed: true
          radius_m: 0.3
          max_distance_m: 0.1648
          farthest_point: [0.375, 0.115]
          route_share_beyond_radius: 0.0
    G23:
      attempt: 4422
      route_length_m: 1.8715
      acceptance:
        bootstrap:
          passed: true
          genomes: 10000
          at_least_counts: [200, 9, 0, 0]
          fraction: 0.0
          threshold: 0.0
        feasibility:
          passed: true
          controller_finished: true
          controller_lights: 4
          controller_time: 0.65
          controller_plan: [left, right, right, left]
          plans_finishing: 14
          plans_tried: 16
          unreachable_lights: []
          route_length_m: 1.8715
          episode_reach_m: 5.0
        coverage:
          passed: true
          radius_m: 0.3
          max_distance_m: 0.1524
          farthest_point: [0.375, 0.085]
          route_share_beyond_radius: 0.0
    G24:
      attempt: 5076
      route_length_m: 1.9733
      acceptance:
        bootstrap:
          passed: true
          genomes: 10000
          at_least_counts: [244, 5, 0, 0]
          fraction: 0.0
          threshold: 0.0
        feasibility:
          passed: true
          controller_finished: true
          controller_lights: 4
          controller_time: 0.82
          controller_plan: [right, left, left, right]
          plans_finishing: 6
          plans_tried: 16
          unreachable_lights: []
          route_length_m: 1.9733
          episode_reach_m: 5.0
        coverage:
          passed: true
          radius_m: 0.3
          max_distance_m: 0.1524
          farthest_point: [0.375, 0.085]
          route_share_beyond_radius: 0.0
    G25:
      attempt: 5567
      route_length_m: 1.6478
      acceptance:
        bootstrap:
          passed: true
          genomes: 10000
          at_least_counts: [218, 0, 0, 0]
          fraction: 0.0
          threshold: 0.0
        feasibility:
          passed: true
          controller_finished: true
          controller_lights: 4
          controller_time: 0.74
          controller_plan: [right, left, right, right]
          plans_finishing: 4
          plans_tried: 16
          unreachable_lights: []
          route_length_m: 1.6478
          episode_reach_m: 5.0
        coverage:
          passed: true
          radius_m: 0.3
          max_distance_m: 0.1648
          farthest_point: [0.375, 0.115]
          route_share_beyond_radius: 0.0
    G26:
      attempt: 5725
      route_length_m: 1.8912
      acceptance:
        bootstrap:
          passed: true
          genomes: 10000
          at_least_counts: [198, 0, 0, 0]
          fraction: 0.0
          threshold: 0.0
        feasibility:
          passed: true
          controller_finished: true
          controller_lights: 4
          controller_time: 0.89
          controller_plan: [right, right, left, left]
          plans_finishing: 3
          plans_tried: 16
          unreachable_lights: []
          route_length_m: 1.8912
          episode_reach_m: 5.0
        coverage:
          passed: true
          radius_m: 0.3
          max_distance_m: 0.1648
          farthest_point: [0.375, 0.115]
          route_share_beyond_radius: 0.0
    G27:
      attempt: 5742
      route_length_m: 1.8061
      acceptance:
        bootstrap:
          passed: true
          genomes: 10000
          at_least_counts: [42, 2, 0, 0]
          fraction: 0.0
          threshold: 0.0
        feasibility:
          passed: true
          controller_finished: true
          controller_lights: 4
          controller_time: 0.67
          controller_plan: [right, right, left, right]
          plans_finishing: 14
          plans_tried: 16
          unreachable_lights: []
          route_length_m: 1.8061
          episode_reach_m: 5.0
        coverage:
          passed: true
          radius_m: 0.3
          max_distance_m: 0.1524
          farthest_point: [0.375, 0.085]
          route_share_beyond_radius: 0.0
    G28:
      attempt: 5929
      route_length_m: 1.3815
      acceptance:
        bootstrap:
          passed: true
          genomes: 10000
          at_least_counts: [213, 18, 0, 0]
          fraction: 0.0
          threshold: 0.0
        feasibility:
          passed: true
          controller_finished: true
          controller_lights: 4
          controller_time: 0.85
          controller_plan: [left, right, right, right]
          plans_finishing: 2
          plans_tried: 16
          unreachable_lights: []
          route_length_m: 1.3815
          episode_reach_m: 5.0
        coverage:
          passed: true
          radius_m: 0.3
          max_distance_m: 0.1648
          farthest_point: [0.375, 0.115]
          route_share_beyond_radius: 0.0
    G29:
      attempt: 5946
      route_length_m: 1.6851
      acceptance:
        bootstrap:
          passed: true
          genomes: 10000
          at_least_counts: [207, 2, 0, 0]
          fraction: 0.0
          threshold: 0.0
        feasibility:
          passed: true
          controller_finished: true
          controller_lights: 4
          controller_time: 0.975
          controller_plan: [left, left, left, right]
          plans_finishing: 2
          plans_tried: 16
          unreachable_lights: []
          route_length_m: 1.6851
          episode_reach_m: 5.0
        coverage:
          passed: true
          radius_m: 0.3
          max_distance_m: 0.1648
          farthest_point: [0.375, 0.115]
          route_share_beyond_radius: 0.0
    G30:
      attempt: 5951
      route_length_m: 1.924
      acceptance:
        bootstrap:
          passed: true
          genomes: 10000
          at_least_counts: [210, 0, 0, 0]
          fraction: 0.0
          threshold: 0.0
        feasibility:
          passed: true
          controller_finished: true
          controller_lights: 4
          controller_time: 0.84
          controller_plan: [right, right, right, left]
          plans_finishing: 3
          plans_tried: 16
          unreachable_lights: []
          route_length_m: 1.924
          episode_reach_m: 5.0
        coverage:
          passed: true
          radius_m: 0.3
          max_distance_m: 0.1648
          farthest_point: [0.375, 0.115]
          route_share_beyond_radius: 0.0
