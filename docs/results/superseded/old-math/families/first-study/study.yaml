seed: 2015
arena_file: null
family:
  file: null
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
experiment:
  preset: paper
  overrides:
    record:
      best_paths: false
relatedness:
  radius: 0.075
