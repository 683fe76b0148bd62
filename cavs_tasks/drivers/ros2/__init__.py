"""The ROS 2 (rclpy) backend: the only package that imports rclpy and message types."""
