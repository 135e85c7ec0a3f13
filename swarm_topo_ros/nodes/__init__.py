"""Thin rclpy node shells around the pure core."""
