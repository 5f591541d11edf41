# A quick look at the study: 4 trails, small populations and few generations (a few minutes).
seed: 7
arena_file: null
family:
  file: null
  trails: 4
  seed: 1
  settings: {genomes: 2000, max_route_share: 0.4, max_attempts: 40000}
  source: arena
  source_lights: null
extra_sources:
  - {name: source-sparse, seed: 2, lights: 5}
experiment:
  preset: paper
  overrides:
    source: {runs: 3, population: 24, generations: 40, ancestors: 30}
    target: {runs: 3, population: 30, generations: 40}
    record: {best_paths: false}
relatedness:
  radius: 0.075
