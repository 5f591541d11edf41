seed: 2015
arena_file: null
family:
  file: ./docs/results/families/frozen/study-seed1.yaml
  trails: 30
  seed: 1
  settings:
    max_route_share: 0.4
    max_attempts: 40000
  source: arena
  source_lights: null
extra_sources:
- name: source-sparse
  seed: 2
  lights: 5
auto_rules:
- probe
- racing
- portfolio
experiment:
  preset: paper
  overrides:
    source:
      algorithms:
      - nsga2
      - mo-cma-es
    record:
      best_paths: false
relatedness:
  radius: 0.075
