"""Encounter-complex topology estimation (pure numpy/scipy/gudhi, no rclpy)."""
