"""Helpers every fb node uses (rclpy): parameters declared and checked; one-line errors."""
