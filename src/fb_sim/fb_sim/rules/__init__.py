"""The rules of the world, for one rover, compiled (numba): one module per concept.

world       World: the per-(arena, task, rover) tables every rule takes; world_for (cached)
kinematics  the wheel limit and the exact arc move
collision   the body touching a wall
ir          the IR beams
light       the light cones and the nearest visible light
scoring     f1, f2, lights reached and switched, the end on the last light
network     the paper's 16-3-2 network
step        Rovers (the state of N rovers), start_rover, move_rover + settle_rover: one step

The schedules that run them: fb_sim.fast (the batched evaluation) and fb_sim.engine.BatchEpisode
(stepping). The oracle they are tested against is fb_sim.reference, written independently.
"""
