"""ROS 2 nodes of fb_controller: thin adapters from topics and services to the library."""
