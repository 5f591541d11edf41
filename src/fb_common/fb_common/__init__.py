"""fb_common: what every fb package shares. Pure library (no rclpy import) except `nodes`."""
