# The paper's protocol (Moshaiov & Tal, Table 1 and section IV). Every number can be overridden
# with `evolve --config FILE` (a partial file of the same shape) or `evolve --set key=value`.
seed: 2015                 # master seed: every run's generator is derived from it
arena_file: null           # null: the arena shipped with fb_sim
source:                    # stage 1: the common source task, all lights on
  task: source
  runs: 10                 # per ancestry (ESO: F2 alone; EMO: F1 and F2)
  population: 56
  generations: 300
  ancestors: nondominated  # the paper: the whole non-dominated set of the union of the EMO
                           # runs' final fronts ("contained 86 individuals" in the paper), and
                           # as many ESO genomes (best by F2); a number k instead keeps the k
                           # best by rank then crowding, padding with dominated genomes
  algorithms: [nsga2]      # the source stage's algorithms: nsga2 (the paper's ESO and EMO groups,
                           # always); adding mo-cma-es (DEAP's MO-CMA-ES, the paper's ref. [17])
                           # adds group source-EMO-CMA (EMO objectives, same runs x population x
                           # generations) and target groups of ancestry EMO-CMA on every task
target:                    # stage 2: the family of target tasks, seeded with the ancestors
  tasks: [T1, T2, T3, T4, T5, T6]
  ancestries: [EMO, ESO, random]   # random: the bootstrap-problem baseline, no ancestors;
                   # auto: the most related set of ancestors.library (no source stage needed)
  runs: 10
  population: null         # null: the size of the EMO ancestor set (the paper's 86 was that)
  generations: 500
  ties: null               # null: nsga2.ties; a rule (random, parents) changes the target
                           # stage's tie rule alone, the source stage (and so the ancestor
                           # sets) staying bit for bit those of nsga2.ties
nsga2:
  eta_c: 15.0              # SBX distribution index (ours to choose: docs/DESIGN.md)
  eta_m: 20.0              # polynomial mutation distribution index
  p_crossover: 1.0         # Table 1: crossover rate 1
  p_mutation: null         # null: 1 / genome length per gene (Table 1: 1/55)
  ties: random             # survival's tie rule, not in the paper: random (pymoo, Deb's code)
                           # or parents (on ties the members already in the population stay;
                           # under the target stage's flat fitness that keeps the ancestors)
  tournament: rank         # what a mating tournament compares before crowding, not in the
                           # paper: rank (the NSGA-II paper's crowded comparison) or dominance
                           # (Deb's C code, pymoo); the same rule with one objective (ESO, target)
record:
  best_paths: true         # drive each best genome through the node graph and record MCAP
ancestors:
  library: null            # an ancestor library (SQLite, `library --help`): `auto` seeds from it;
                           # evolve --library FILE sets it and stores the run's EMO/ESO sets in it
  rule: probe              # how auto chooses (fb_evolution.choice): probe (generation 0, the
                           # set whose genomes reach most lights), racing (successive halving of
                           # short runs from each set), portfolio (seeds from every set in
                           # proportion to its genomes at the best level the probe saw)
  charge: true             # the rule's evaluations count against the auto run's budget (fewer
                           # generations), so it spends what a fixed choice spends
