"""ros2 launch occ_forecast_ros forecaster.launch.py [params_file:=...] [cloud_topic:=...]
[odom_topic:=...] [use_sim_time:=true] [autostart:=false]

Starts the forecaster node with the installed config/forecaster.param.yaml (or the one
given; set the checkpoint there) and remaps its inputs to the vehicle's topics. It is a
lifecycle node: autostart:=false leaves it unconfigured for a lifecycle manager (e.g.
Nav2's lifecycle_manager with "forecaster" in node_names).
"""
import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node


def generate_launch_description() -> LaunchDescription:
    share = get_package_share_directory("occ_forecast_ros")
    args = [
        DeclareLaunchArgument("params_file", default_value=os.path.join(
            share, "config", "forecaster.param.yaml"), description="node parameter file"),
        DeclareLaunchArgument("cloud_topic", default_value="/points",
                              description="sensor_msgs/PointCloud2 input"),
        DeclareLaunchArgument("odom_topic", default_value="/odom",
                              description="nav_msgs/Odometry input"),
        DeclareLaunchArgument("use_sim_time", default_value="false",
                              description="use /clock (e.g. with occ-forecast replay --clock)"),
        DeclareLaunchArgument("autostart", default_value="true",
                              description="configure and activate at start-up (false: wait "
                                          "for a lifecycle manager)"),
    ]
    node = Node(
        package="occ_forecast_ros",
        executable="forecaster",
        name="forecaster",
        output="screen",
        parameters=[LaunchConfiguration("params_file"),
                    {"use_sim_time": LaunchConfiguration("use_sim_time"),
                     "autostart": LaunchConfiguration("autostart")}],
        remappings=[("~/input/pointcloud", LaunchConfiguration("cloud_topic")),
                    ("~/input/odometry", LaunchConfiguration("odom_topic"))],
    )
    return LaunchDescription(args + [node])
