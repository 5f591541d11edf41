seed: 2015
arena_file: null
source:
  task: source
  runs: 10
  population: 56
  generations: 300
  ancestors: 86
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
  population: 86
  generations: 500
nsga2:
  eta_c: 15.0
  eta_m: 20.0
  p_crossover: 1.0
  p_mutation: null
  ties: parents
record:
  best_paths: true
ancestors:
  library: null
