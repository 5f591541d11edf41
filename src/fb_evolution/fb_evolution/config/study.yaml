# The study over generated trails (fb_evolution.study): FB with the paper's numbers on N trails.
# Override with `study --config FILE` (a partial file of this layout) or `study --set key=value`.
seed: 2015                 # master seed of the evolution (every run's generator derives from it)
arena_file: null           # the base maze (null: the arena shipped with fb_sim)
family:                    # the trails: fb_sim.families (see the fb_sim README)
  file: null               # an existing family file; null: generate one with the settings below
  trails: 30               # N
  seed: 1                  # the generator's seed
  settings:                # overrides of fb_sim/config/family_generator.yaml
    max_route_share: 0.4   # routes up to 2.0 m, the length of the shipped trails (1.53-1.98 m)
    max_attempts: 40000    # shorter routes are rarer: about 600 candidates per accepted trail
  source: arena            # arena: the base arena's source task; generated: a new light layout
  source_lights: null      # with source: generated, exactly this many lights (null: until covered)
extra_sources:             # further source tasks (generated layouts): their EMO and ESO ancestors
  - {name: source-sparse, seed: 2, lights: 5}  # go to the library and seed every trail too
auto_rules: [probe, racing, portfolio]  # the automatic choice's rules, each a further start
                           # auto-<rule> on every trail (fb_evolution.choice; after the rest)
experiment:
  preset: paper            # the evolve preset every trail is evolved with
  overrides:               # merged over the preset (evolve --config layout); tasks are the trails
    source: {algorithms: [nsga2, mo-cma-es]}  # a further start, EMO-CMA (main source task only)
    record: {best_paths: false}
relatedness:
  radius: 0.075            # m: a route point within this of a path (or source route) is covered
