"""fb_evolution: pure library (no rclpy import); the ROS 2 nodes live in fb_evolution.nodes."""
