"""Switching control of tau_exit: schedules, the adaptive policy, and the topological map (pure, no rclpy)."""
