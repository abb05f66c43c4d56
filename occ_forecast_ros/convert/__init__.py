"""Dataset converters: KITTI, nuScenes and Argoverse 2 logs to rosbag2 in ROS axes."""
