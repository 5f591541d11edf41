# Settings of the task-family generator (fb_sim.families, the `families` command); validated on
# load. `families generate --settings FILE` reads a file like this one (any subset of the keys;
# the rest keep the values below) and `--set key=value` overrides single keys. Every generated
# family file records the settings it was made with (generator.settings), and `families check`
# re-verifies its trails with them. Units: metres.

# Candidate light positions: the lattice offset + k * spacing in x and in y (the cell centres of
# the shipped maze's 15 cm grid), inside the arena and reachable from the start.
light_spacing: 0.15
light_offset: 0.075

# Structural constraints of a trail (checked before the acceptance test):
min_wall_clearance: 0.07   # every light's centre at least this far from every wall
hidden_from_start: true    # light 1 out of the start's line of sight (a wall crosses the segment)
max_route_share: 0.5       # shortest free route start -> l1 -> ... -> l4 at most this share of
                           # the distance full speed covers in an episode (5 m on the shipped arena)
min_route_m: 0.6           # ... and at least this long
# (always: 4 distinct lights, consecutive lights out of each other's line of sight, every light
# reachable by the body from the start)

# The acceptance test (fb_sim.acceptance) every kept trail passes:
genomes: 10000             # check 1: random genomes per trail
threshold: 0.0002          # check 1: at most 1 in 5,000 of them reach 3 lights (stricter than the
                           # acceptance command's 1 in 2,000 of fb-family-1's time, since sampling
                           # many candidates favours ones that pass by luck; the command's default
                           # is now 0, none: `acceptance --threshold 0.0002` applies this rule)
coverage_radius: 0.30      # check 3: every route point this close (along free space) to a source light
grid_step: 0.01            # the free-space grid (flood fill, shortest routes, coverage)

max_attempts: 5000         # sampled candidate trails before giving up (error, exit status 1)
