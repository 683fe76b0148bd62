"""Processes that compose a backend with rclpy: the layer where a simulator meets ROS 2.

- :mod:`~cavs_tasks.nodes.sim_node`: the simulator as ROS 2 nodes (``cavs-tasks sim-node``).
- :mod:`~cavs_tasks.nodes.camera_node`: the real fingertip cameras as a ROS 2 node
  (``cavs-tasks camera-node``), reading them through :mod:`~cavs_tasks.nodes.capture`
  (OpenCV, no rclpy) from the sources of :mod:`~cavs_tasks.nodes.sources`.

A node may import the simulator, perception and the ROS 2 drivers together; the drivers
themselves never import each other. Importing this package imports nothing heavy.
"""
