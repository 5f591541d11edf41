# A quick look: the same pipeline as `paper`, tiny (well under a minute end to end).
seed: 7
arena_file: null
source:
  task: source
  runs: 2
  population: 12
  generations: 4
  ancestors: 12            # fixed: two tiny runs' non-dominated set may exceed the population
  algorithms: [nsga2]      # add mo-cma-es for the MO-CMA-ES EMO source group (paper.yaml)
target:
  tasks: [T1, T2, T3, T4, T5, T6]
  ancestries: [EMO, ESO, random]
  runs: 2
  population: 12
  generations: 4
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
  charge: false            # not charged: the probe would cost most of smoke's few generations
