# A quick look at the study: 4 trails, smaller populations and fewer generations (about a minute).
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
auto_rules: [probe, racing, portfolio]
experiment:
  preset: paper
  overrides:
    source: {runs: 5, population: 40, generations: 100, ancestors: 40}
    target: {runs: 5, population: 40, generations: 100}
    record: {best_paths: false}
relatedness:
  radius: 0.075
