"""ROS 2 nodes of fb_evolution: thin adapters from topics and services to the library."""
