# Statistics of one generation of an evolution run; published on `generation_stats` by evolve.
builtin_interfaces/Time stamp  # wall-clock time the generation was evaluated
string stage                   # "source" or "target"
string ancestry                # source stage: "EMO" or "ESO"; target stage: "EMO", "ESO" or "random"
string task                    # task name ("source", "T1", ...)
uint32 run                     # run index within the stage, from 0
uint32 generation              # generation index, from 0 (the evaluated initial population)
uint32 generations             # generations of the run
uint32 population_size         # individuals evaluated this generation
string[] objective_names       # names of the objectives, e.g. ["f1_obstacle_avoidance", "f2_light_reaching"]
bool[] maximise                # per objective: true if higher is better
float64[] best                 # per objective: best value in the population
float64[] mean                 # per objective: population mean
float64 solved_fraction        # target stage: share of the population that lit the last light, [0, 1]; 0 at source stage
