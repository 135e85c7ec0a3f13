"""Launching the node graph as separate processes (``runner.launch``) without the ros2 launch tool."""
