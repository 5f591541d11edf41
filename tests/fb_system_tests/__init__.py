"""Helpers shared by fb's system tests (process and ROS-domain isolation)."""
