"""Cockroach-swarm simulator (pure numpy/shapely, no rclpy)."""
