# The simulator's episode at one step; published on `episode_state` after every step and reset.
std_msgs/Header header         # stamp: simulation time of this step (also on /clock); frame_id: the odometry frame
string task                    # task name of the arena file (e.g. "source", "T1")
uint64 seed                    # seed given at reset (recorded for provenance; the simulation is noise-free)
uint32 step                    # steps taken since reset (0 right after reset)
uint32 max_steps               # episode length in steps (200 in the paper)
float64 step_duration          # seconds of simulated time per step (5 s in the paper)
float64 x                      # rover centre in the odometry frame, m
float64 y                      # rover centre in the odometry frame, m
float64 theta                  # heading, rad, counter-clockwise from the x axis
float64 left_wheel_speed       # wheel surface speed applied during the last step, m/s
float64 right_wheel_speed      # wheel surface speed applied during the last step, m/s
bool[] lights_on               # per light of the task, in arena-file order: lit now
uint32 lights_reached          # lights stepped on so far
bool crashed                   # the body touched a wall (the episode has ended)
bool done                      # the episode has ended (crashed, finished the trail, all lights off, or max step)
EpisodeResult result           # fitness so far; final once done is true
