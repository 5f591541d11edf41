seed: 2019
arena_file: null
family:
  file: docs/results/families/frozen/study-seed1.yaml
  trails: 30
  seed: 1
  settings:
    max_route_share: 0.4
    max_attempts: 40000
  source: arena
  source_lights: null
extra_sources: []
auto_rules: []
experiment:
  preset: paper
  overrides:
    source:
      algorithms:
      - nsga2
    record:
      best_paths: false
    target:
      ancestries:
      - EMO
      - ESO
      - random
      runs: 2
relatedness:
  radius: 0.075
