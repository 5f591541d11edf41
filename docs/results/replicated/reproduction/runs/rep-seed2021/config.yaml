seed: 2021
arena_file: null
source:
  task: source
  runs: 10
  population: 56
  generations: 300
  ancestors: nondominated
  algorithms:
  - nsga2
target:
  tasks:
  - T1
  - T2
  - T3
  - T4
  - T5
  - T6
  ancestries:
  - EMO
  - ESO
  - random
  runs: 10
  population: null
  generations: 500
  ties: null
nsga2:
  eta_c: 15.0
  eta_m: 20.0
  p_crossover: 1.0
  p_mutation: null
  ties: random
  tournament: rank
record:
  best_paths: true
ancestors:
  library: null
  rule: probe
  charge: true
