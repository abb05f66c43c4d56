"""The ROS 2 edge: rclpy node, message conversions and bag replay (the only place rclpy is imported)."""
