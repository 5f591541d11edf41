# A task family made by the generator (fb_sim.families):
#   families generate --trails 24 --seed 2 ...
# An arena file (fb_sim.arena.load_arena): walls, start and episode of the base arena fb-family-2,
# the source task, and the generated target trails. `generator` records the seed, the settings
# and every trail's acceptance verdicts; re-verify with `families check FILE`.
# Do not edit by hand: the file is the family's identity (its sha256 is recorded with every run).
# The study added the source task(s) source-sparse to the family file it was given (the trails are unchanged).
name: fb-family-2-generated-seed2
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
start: {x: 0.825, y: 0.075, theta: 3.141592653589793}
episode: {step_duration: 5.0, max_steps: 200, light_reward: 50.0}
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
  source-sparse:
    kind: source
    description: 5 lights on (a further generated source layout, seed 2; added by
      the study)
    lights:
    - [0.225, 0.225]
    - [0.675, 0.675]
    - [0.525, 0.075]
    - [0.075, 0.525]
    - [0.525, 0.525]
  G01:
    kind: target
    description: 'generated trail (seed 2, attempt 321): shortest free route 1.88
      m'
    trail:
    - [0.675, 0.225]
    - [0.525, 0.075]
    - [0.525, 0.375]
    - [0.825, 0.675]
  G02:
    kind: target
    description: 'generated trail (seed 2, attempt 334): shortest free route 1.89
      m'
    trail:
    - [0.075, 0.375]
    - [0.525, 0.525]
    - [0.375, 0.375]
    - [0.225, 0.225]
  G03:
    kind: target
    description: 'generated trail (seed 2, attempt 469): shortest free route 1.81
      m'
    trail:
    - [0.675, 0.225]
    - [0.525, 0.075]
    - [0.525, 0.375]
    - [0.075, 0.225]
  G04:
    kind: target
    description: 'generated trail (seed 2, attempt 520): shortest free route 1.68
      m'
    trail:
    - [0.675, 0.225]
    - [0.375, 0.075]
    - [0.675, 0.375]
    - [0.225, 0.075]
  G05:
    kind: target
    description: 'generated trail (seed 2, attempt 684): shortest free route 1.98
      m'
    trail:
    - [0.675, 0.375]
    - [0.075, 0.075]
    - [0.675, 0.225]
    - [0.525, 0.075]
  G06:
    kind: target
    description: 'generated trail (seed 2, attempt 812): shortest free route 1.92
      m'
    trail:
    - [0.675, 0.375]
    - [0.225, 0.075]
    - [0.525, 0.525]
    - [0.375, 0.375]
  G07:
    kind: target
    description: 'generated trail (seed 2, attempt 1398): shortest free route 1.72
      m'
    trail:
    - [0.675, 0.225]
    - [0.825, 0.075]
    - [0.225, 0.375]
    - [0.075, 0.675]
  G08:
    kind: target
    description: 'generated trail (seed 2, attempt 1522): shortest free route 1.90
      m'
    trail:
    - [0.675, 0.225]
    - [0.375, 0.075]
    - [0.525, 0.375]
    - [0.075, 0.075]
  G09:
    kind: target
    description: 'generated trail (seed 2, attempt 1869): shortest free route 1.51
      m'
    trail:
    - [0.675, 0.225]
    - [0.225, 0.075]
    - [0.075, 0.225]
    - [0.525, 0.525]
  G10:
    kind: target
    description: 'generated trail (seed 2, attempt 2142): shortest free route 1.93
      m'
    trail:
    - [0.675, 0.225]
    - [0.375, 0.075]
    - [0.225, 0.375]
    - [0.825, 0.525]
  G11:
    kind: target
    description: 'generated trail (seed 2, attempt 2399): shortest free route 1.72
      m'
    trail:
    - [0.675, 0.225]
    - [0.075, 0.075]
    - [0.225, 0.225]
    - [0.375, 0.675]
  G12:
    kind: target
    description: 'generated trail (seed 2, attempt 2459): shortest free route 1.75
      m'
    trail:
    - [0.675, 0.375]
    - [0.075, 0.075]
    - [0.375, 0.375]
    - [0.225, 0.225]
  G13:
    kind: target
    description: 'generated trail (seed 2, attempt 2539): shortest free route 1.87
      m'
    trail:
    - [0.675, 0.375]
    - [0.225, 0.075]
    - [0.075, 0.375]
    - [0.375, 0.075]
  G14:
    kind: target
    description: 'generated trail (seed 2, attempt 2550): shortest free route 1.67
      m'
    trail:
    - [0.675, 0.225]
    - [0.375, 0.075]
    - [0.525, 0.525]
    - [0.675, 0.675]
  G15:
    kind: target
    description: 'generated trail (seed 2, attempt 2792): shortest free route 1.87
      m'
    trail:
    - [0.675, 0.375]
    - [0.225, 0.075]
    - [0.075, 0.525]
    - [0.375, 0.375]
  G16:
    kind: target
    description: 'generated trail (seed 2, attempt 2811): shortest free route 1.77
      m'
    trail:
    - [0.675, 0.225]
    - [0.075, 0.525]
    - [0.225, 0.375]
    - [0.525, 0.525]
  G17:
    kind: target
    description: 'generated trail (seed 2, attempt 2854): shortest free route 1.57
      m'
    trail:
    - [0.675, 0.225]
    - [0.225, 0.075]
    - [0.075, 0.375]
    - [0.375, 0.075]
  G18:
    kind: target
    description: 'generated trail (seed 2, attempt 3501): shortest free route 1.51
      m'
    trail:
    - [0.675, 0.225]
    - [0.375, 0.075]
    - [0.075, 0.225]
    - [0.525, 0.525]
  G19:
    kind: target
    description: 'generated trail (seed 2, attempt 3558): shortest free route 1.95
      m'
    trail:
    - [0.225, 0.375]
    - [0.075, 0.525]
    - [0.375, 0.375]
    - [0.075, 0.075]
  G20:
    kind: target
    description: 'generated trail (seed 2, attempt 3798): shortest free route 1.98
      m'
    trail:
    - [0.675, 0.225]
    - [0.375, 0.075]
    - [0.075, 0.375]
    - [0.825, 0.675]
  G21:
    kind: target
    description: 'generated trail (seed 2, attempt 4305): shortest free route 1.32
      m'
    trail:
    - [0.675, 0.225]
    - [0.375, 0.075]
    - [0.225, 0.375]
    - [0.075, 0.525]
  G22:
    kind: target
    description: 'generated trail (seed 2, attempt 4623): shortest free route 1.90
      m'
    trail:
    - [0.675, 0.225]
    - [0.075, 0.075]
    - [0.225, 0.225]
    - [0.825, 0.675]
  G23:
    kind: target
    description: 'generated trail (seed 2, attempt 4903): shortest free route 1.83
      m'
    trail:
    - [0.675, 0.225]
    - [0.225, 0.075]
    - [0.075, 0.375]
    - [0.675, 0.675]
  G24:
    kind: target
    description: 'generated trail (seed 2, attempt 5537): shortest free route 1.42
      m'
    trail:
    - [0.675, 0.225]
    - [0.525, 0.075]
    - [0.075, 0.225]
    - [0.525, 0.375]
generator:
  seed: 2
  base_arena: {name: fb-family-2, file: arena.yaml, sha256: 6730ef4b2d1c61e22529d8bb42d891c75fb55e7825fd53bc2dd0a545759ed381}
  source_layout: base arena
  settings: {light_spacing: 0.15, light_offset: 0.075, min_wall_clearance: 0.07, hidden_from_start: true,
    max_route_share: 0.4, min_route_m: 0.6, genomes: 10000, threshold: 0.0, coverage_radius: 0.3,
    grid_step: 0.01, max_attempts: 40000}
  attempts: 5537
  attempts_per_trail: 230.708
  rejections: {duplicate: 208, distinct: 881, route_long: 4375, feasibility: 47, bootstrap: 2}
  bootstrap_genomes: task_rng(seed, trail name) of fb_sim.acceptance
  trails:
    G01:
      attempt: 321
      route_length_m: 1.8785
      acceptance:
        bootstrap:
          passed: true
          genomes: 10000
          at_least_counts: [220, 13, 0, 0]
          fraction: 0.0
          threshold: 0.0
        feasibility:
          passed: true
          controller_finished: true
          controller_lights: 4
          controller_time: 0.72
          controller_plan: [left, right, left, right]
          plans_finishing: 7
          plans_tried: 16
          unreachable_lights: []
          route_length_m: 1.8785
          episode_reach_m: 5.0
        coverage:
          passed: true
          radius_m: 0.3
          max_distance_m: 0.1524
          farthest_point: [0.375, 0.085]
          route_share_beyond_radius: 0.0
    G02:
      attempt: 334
      route_length_m: 1.894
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
          controller_time: 0.855
          controller_plan: [left, left, left, left]
          plans_finishing: 2
          plans_tried: 16
          unreachable_lights: []
          route_length_m: 1.894
          episode_reach_m: 5.0
        coverage:
          passed: true
          radius_m: 0.3
          max_distance_m: 0.15
          farthest_point: [0.825, 0.075]
          route_share_beyond_radius: 0.0
    G03:
      attempt: 469
      route_length_m: 1.8127
      acceptance:
        bootstrap:
          passed: true
          genomes: 10000
          at_least_counts: [216, 19, 0, 0]
          fraction: 0.0
          threshold: 0.0
        feasibility:
          passed: true
          controller_finished: true
          controller_lights: 4
          controller_time: 0.675
          controller_plan: [left, right, left, left]
          plans_finishing: 13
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
    G04:
      attempt: 520
      route_length_m: 1.6815
      acceptance:
        bootstrap:
          passed: true
          genomes: 10000
          at_least_counts: [234, 2, 0, 0]
          fraction: 0.0
          threshold: 0.0
        feasibility:
          passed: true
          controller_finished: true
          controller_lights: 4
          controller_time: 0.97
          controller_plan: [left, right, right, left]
          plans_finishing: 1
          plans_tried: 16
          unreachable_lights: []
          route_length_m: 1.6815
          episode_reach_m: 5.0
        coverage:
          passed: true
          radius_m: 0.3
          max_distance_m: 0.1648
          farthest_point: [0.375, 0.115]
          route_share_beyond_radius: 0.0
    G05:
      attempt: 684
      route_length_m: 1.9815
      acceptance:
        bootstrap:
          passed: true
          genomes: 10000
          at_least_counts: [38, 0, 0, 0]
          fraction: 0.0
          threshold: 0.0
        feasibility:
          passed: true
          controller_finished: true
          controller_lights: 4
          controller_time: 0.76
          controller_plan: [left, left, right, left]
          plans_finishing: 8
          plans_tried: 16
          unreachable_lights: []
          route_length_m: 1.9815
          episode_reach_m: 5.0
        coverage:
          passed: true
          radius_m: 0.3
          max_distance_m: 0.1648
          farthest_point: [0.375, 0.115]
          route_share_beyond_radius: 0.0
    G06:
      attempt: 812
      route_length_m: 1.9217
      acceptance:
        bootstrap:
          passed: true
          genomes: 10000
          at_least_counts: [37, 0, 0, 0]
          fraction: 0.0
          threshold: 0.0
        feasibility:
          passed: true
          controller_finished: true
          controller_lights: 4
          controller_time: 0.86
          controller_plan: [left, right, right, left]
          plans_finishing: 3
          plans_tried: 16
          unreachable_lights: []
          route_length_m: 1.9217
          episode_reach_m: 5.0
        coverage:
          passed: true
          radius_m: 0.3
          max_distance_m: 0.1648
          farthest_point: [0.375, 0.115]
          route_share_beyond_radius: 0.0
    G07:
      attempt: 1398
      route_length_m: 1.7247
      acceptance:
        bootstrap:
          passed: true
          genomes: 10000
          at_least_counts: [212, 3, 0, 0]
          fraction: 0.0
          threshold: 0.0
        feasibility:
          passed: true
          controller_finished: true
          controller_lights: 4
          controller_time: 0.705
          controller_plan: [right, right, left, right]
          plans_finishing: 1
          plans_tried: 16
          unreachable_lights: []
          route_length_m: 1.7247
          episode_reach_m: 5.0
        coverage:
          passed: true
          radius_m: 0.3
          max_distance_m: 0.1524
          farthest_point: [0.375, 0.085]
          route_share_beyond_radius: 0.0
    G08:
      attempt: 1522
      route_length_m: 1.8982
      acceptance:
        bootstrap:
          passed: true
          genomes: 10000
          at_least_counts: [220, 3, 0, 0]
          fraction: 0.0
          threshold: 0.0
        feasibility:
          passed: true
          controller_finished: true
          controller_lights: 4
          controller_time: 0.865
          controller_plan: [left, right, left, left]
          plans_finishing: 7
          plans_tried: 16
          unreachable_lights: []
          route_length_m: 1.8982
          episode_reach_m: 5.0
        coverage:
          passed: true
          radius_m: 0.3
          max_distance_m: 0.1524
          farthest_point: [0.375, 0.085]
          route_share_beyond_radius: 0.0
    G09:
      attempt: 1869
      route_length_m: 1.5061
      acceptance:
        bootstrap:
          passed: true
          genomes: 10000
          at_least_counts: [225, 4, 0, 0]
          fraction: 0.0
          threshold: 0.0
        feasibility:
          passed: true
          controller_finished: true
          controller_lights: 4
          controller_time: 0.71
          controller_plan: [left, right, left, right]
          plans_finishing: 16
          plans_tried: 16
          unreachable_lights: []
          route_length_m: 1.5061
          episode_reach_m: 5.0
        coverage:
          passed: true
          radius_m: 0.3
          max_distance_m: 0.1648
          farthest_point: [0.375, 0.115]
          route_share_beyond_radius: 0.0
    G10:
      attempt: 2142
      route_length_m: 1.931
      acceptance:
        bootstrap:
          passed: true
          genomes: 10000
          at_least_counts: [236, 1, 0, 0]
          fraction: 0.0
          threshold: 0.0
        feasibility:
          passed: true
          controller_finished: true
          controller_lights: 4
          controller_time: 0.83
          controller_plan: [right, left, left, right]
          plans_finishing: 8
          plans_tried: 16
          unreachable_lights: []
          route_length_m: 1.931
          episode_reach_m: 5.0
        coverage:
          passed: true
          radius_m: 0.3
          max_distance_m: 0.1524
          farthest_point: [0.375, 0.085]
          route_share_beyond_radius: 0.0
    G11:
      attempt: 2399
      route_length_m: 1.7178
      acceptance:
        bootstrap:
          passed: true
          genomes: 10000
          at_least_counts: [198, 1, 0, 0]
          fraction: 0.0
          threshold: 0.0
        feasibility:
          passed: true
          controller_finished: true
          controller_lights: 4
          controller_time: 0.795
          controller_plan: [right, right, right, left]
          plans_finishing: 3
          plans_tried: 16
          unreachable_lights: []
          route_length_m: 1.7178
          episode_reach_m: 5.0
        coverage:
          passed: true
          radius_m: 0.3
          max_distance_m: 0.2096
          farthest_point: [0.395, 0.665]
          route_share_beyond_radius: 0.0
    G12:
      attempt: 2459
      route_length_m: 1.7495
      acceptance:
        bootstrap:
          passed: true
          genomes: 10000
          at_least_counts: [50, 0, 0, 0]
          fraction: 0.0
          threshold: 0.0
        feasibility:
          passed: true
          controller_finished: true
          controller_lights: 4
          controller_time: 0.69
          controller_plan: [left, left, left, left]
          plans_finishing: 1
          plans_tried: 16
          unreachable_lights: []
          route_length_m: 1.7495
          episode_reach_m: 5.0
        coverage:
          passed: true
          radius_m: 0.3
          max_distance_m: 0.1648
          farthest_point: [0.375, 0.115]
          route_share_beyond_radius: 0.0
    G13:
      attempt: 2539
      route_length_m: 1.8715
      acceptance:
        bootstrap:
          passed: true
          genomes: 10000
          at_least_counts: [39, 0, 0, 0]
          fraction: 0.0
          threshold: 0.0
        feasibility:
          passed: true
          controller_finished: true
          controller_lights: 4
          controller_time: 0.89
          controller_plan: [right, right, left, right]
          plans_finishing: 1
          plans_tried: 16
          unreachable_lights: []
          route_length_m: 1.8715
          episode_reach_m: 5.0
        coverage:
          passed: true
          radius_m: 0.3
          max_distance_m: 0.1648
          farthest_point: [0.375, 0.115]
          route_share_beyond_radius: 0.0
    G14:
      attempt: 2550
      route_length_m: 1.6699
      acceptance:
        bootstrap:
          passed: true
          genomes: 10000
          at_least_counts: [224, 2, 0, 0]
          fraction: 0.0
          threshold: 0.0
        feasibility:
          passed: true
          controller_finished: true
          controller_lights: 4
          controller_time: 0.795
          controller_plan: [right, left, right, right]
          plans_finishing: 5
          plans_tried: 16
          unreachable_lights: []
          route_length_m: 1.6699
          episode_reach_m: 5.0
        coverage:
          passed: true
          radius_m: 0.3
          max_distance_m: 0.1524
          farthest_point: [0.375, 0.085]
          route_share_beyond_radius: 0.0
    G15:
      attempt: 2792
      route_length_m: 1.8715
      acceptance:
        bootstrap:
          passed: true
          genomes: 10000
          at_least_counts: [35, 0, 0, 0]
          fraction: 0.0
          threshold: 0.0
        feasibility:
          passed: true
          controller_finished: true
          controller_lights: 4
          controller_time: 0.735
          controller_plan: [right, left, right, right]
          plans_finishing: 16
          plans_tried: 16
          unreachable_lights: []
          route_length_m: 1.8715
          episode_reach_m: 5.0
        coverage:
          passed: true
          radius_m: 0.3
          max_distance_m: 0.1648
          farthest_point: [0.375, 0.115]
          route_share_beyond_radius: 0.0
    G16:
      attempt: 2811
      route_length_m: 1.774
      acceptance:
        bootstrap:
          passed: true
          genomes: 10000
          at_least_counts: [217, 0, 0, 0]
          fraction: 0.0
          threshold: 0.0
        feasibility:
          passed: true
          controller_finished: true
          controller_lights: 4
          controller_time: 0.795
          controller_plan: [right, right, right, left]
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
    G17:
      attempt: 2854
      route_length_m: 1.5715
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
          controller_time: 0.85
          controller_plan: [left, right, right, right]
          plans_finishing: 1
          plans_tried: 16
          unreachable_lights: []
          route_length_m: 1.5715
          episode_reach_m: 5.0
        coverage:
          passed: true
          radius_m: 0.3
          max_distance_m: 0.1648
          farthest_point: [0.375, 0.115]
          route_share_beyond_radius: 0.0
    G18:
      attempt: 3501
      route_length_m: 1.5061
      acceptance:
        bootstrap:
          passed: true
          genomes: 10000
          at_least_counts: [215, 0, 0, 0]
          fraction: 0.0
          threshold: 0.0
        feasibility:
          passed: true
          controller_finished: true
          controller_lights: 4
          controller_time: 0.7
          controller_plan: [left, right, left, right]
          plans_finishing: 16
          plans_tried: 16
          unreachable_lights: []
          route_length_m: 1.5061
          episode_reach_m: 5.0
        coverage:
          passed: true
          radius_m: 0.3
          max_distance_m: 0.1524
          farthest_point: [0.375, 0.085]
          route_share_beyond_radius: 0.0
    G19:
      attempt: 3558
      route_length_m: 1.9451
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
          controller_time: 0.775
          controller_plan: [left, right, left, left]
          plans_finishing: 8
          plans_tried: 16
          unreachable_lights: []
          route_length_m: 1.9451
          episode_reach_m: 5.0
        coverage:
          passed: true
          radius_m: 0.3
          max_distance_m: 0.15
          farthest_point: [0.825, 0.075]
          route_share_beyond_radius: 0.0
    G20:
      attempt: 3798
      route_length_m: 1.9795
      acceptance:
        bootstrap:
          passed: true
          genomes: 10000
          at_least_counts: [211, 3, 0, 0]
          fraction: 0.0
          threshold: 0.0
        feasibility:
          passed: true
          controller_finished: true
          controller_lights: 4
          controller_time: 0.955
          controller_plan: [right, left, right, left]
          plans_finishing: 3
          plans_tried: 16
          unreachable_lights: []
          route_length_m: 1.9795
          episode_reach_m: 5.0
        coverage:
          passed: true
          radius_m: 0.3
          max_distance_m: 0.1524
          farthest_point: [0.375, 0.085]
          route_share_beyond_radius: 0.0
    G21:
      attempt: 4305
      route_length_m: 1.323
      acceptance:
        bootstrap:
          passed: true
          genomes: 10000
          at_least_counts: [211, 6, 0, 0]
          fraction: 0.0
          threshold: 0.0
        feasibility:
          passed: true
          controller_finished: true
          controller_lights: 4
          controller_time: 0.605
          controller_plan: [right, left, left, left]
          plans_finishing: 5
          plans_tried: 16
          unreachable_lights: []
          route_length_m: 1.323
          episode_reach_m: 5.0
        coverage:
          passed: true
          radius_m: 0.3
          max_distance_m: 0.1524
          farthest_point: [0.375, 0.085]
          route_share_beyond_radius: 0.0
    G22:
      attempt: 4623
      route_length_m: 1.901
      acceptance:
        bootstrap:
          passed: true
          genomes: 10000
          at_least_counts: [218, 1, 0, 0]
          fraction: 0.0
          threshold: 0.0
        feasibility:
          passed: true
          controller_finished: true
          controller_lights: 4
          controller_time: 0.86
          controller_plan: [right, right, right, left]
          plans_finishing: 3
          plans_tried: 16
          unreachable_lights: []
          route_length_m: 1.901
          episode_reach_m: 5.0
        coverage:
          passed: true
          radius_m: 0.3
          max_distance_m: 0.1648
          farthest_point: [0.375, 0.115]
          route_share_beyond_radius: 0.0
    G23:
      attempt: 4903
      route_length_m: 1.8295
      acceptance:
        bootstrap:
          passed: true
          genomes: 10000
          at_least_counts: [234, 1, 0, 0]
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
    G24:
      attempt: 5537
      route_length_m: 1.4205
      acceptance:
        bootstrap:
          passed: true
          genomes: 10000
          at_least_counts: [214, 14, 0, 0]
          fraction: 0.0
          threshold: 0.0
        feasibility:
          passed: true
          controller_finished: true
          controller_lights: 4
          controller_time: 0.545
          controller_plan: [left, right, left, left]
          plans_finishing: 14
          plans_tried: 16
          unreachable_lights: []
          route_length_m: 1.4205
          episode_reach_m: 5.0
        coverage:
          passed: true
          radius_m: 0.3
          max_distance_m: 0.1524
          farthest_point: [0.375, 0.085]
          route_share_beyond_radius: 0.0
