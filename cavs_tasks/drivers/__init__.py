"""Backends: the interfaces (base), the simulator (sim) and the ROS 2 robot (ros2)."""
