seed: 2019
arena_file: runs/replicated/s1-seed2019/family.yaml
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
  - G01
  - G02
  - G03
  - G04
  - G05
  - G06
  - G07
  - G08
  - G09
  - G10
  - G11
  - G12
  - G13
  - G14
  - G15
  - G16
  - G17
  - G18
  - G19
  - G20
  - G21
  - G22
  - G23
  - G24
  - G25
  - G26
  - G27
  - G28
  - G29
  - G30
  ancestries:
  - EMO
  - ESO
  - random
  runs: 2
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
  best_paths: false
ancestors:
  library: null
  rule: probe
  charge: true
