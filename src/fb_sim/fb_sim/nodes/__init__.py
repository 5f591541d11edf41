"""ROS 2 nodes of fb_sim: thin adapters from topics and services to the library."""
