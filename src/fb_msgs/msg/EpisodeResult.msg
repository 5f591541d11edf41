# The outcome of one episode of one rover on one task (fb_sim's engine computes it).
float64 f1_obstacle_avoidance  # F1 of the paper, eq. (1): mean of V(1-sqrt(dv))(1-I) over max step; [0, 1], higher is better
float64 f2_light_reaching      # F2 of the paper, eq. (2): mean of f2 (H=50 on reaching a light, else 1/(1+d), d in cm) over max step; [0, 50], higher is better
float64 target_time            # target-task fitness: time to light the last light of the trail / episode time; (0, 1], 1 if never (minimised)
uint32 lights_reached          # lights stepped on during the episode (source: any lit light; target: in trail order)
uint32 steps_survived          # steps completed before the episode ended (max step if it did not crash or finish)
bool crashed                   # true if the body touched a wall, which ends the episode
