"""ament_python package: `ros2 run occ_forecast_ros forecaster` and the `occ-forecast` tool."""
from glob import glob

from setuptools import find_packages, setup

PACKAGE = "occ_forecast_ros"

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(exclude=["test", "test.*"]),
    package_data={PACKAGE: ["sensors/data/*.json"]},
    data_files=[
        ("share/ament_index/resource_index/packages", [f"resource/{PACKAGE}"]),
        (f"share/{PACKAGE}", ["package.xml"]),
        (f"share/{PACKAGE}/config", glob("config/*.yaml") + glob("config/*.xml")),
        (f"share/{PACKAGE}/launch", glob("launch/*.py")),
        (f"share/{PACKAGE}/models", glob("models/*.pt")),
        # each checkpoint's int8 network (occ-forecast quantize), in its folder beside it
        *[(f"share/{PACKAGE}/{folder}", glob(f"{folder}/*")) for folder in glob("models/*.int8")],
    ],
    install_requires=["setuptools"],
    zip_safe=False,
    maintainer="occ_forecast_ros maintainers",
    maintainer_email="maintainers@occ-forecast-ros.dev",
    description="4D occupancy forecasting from LiDAR with a differentiable voxel renderer, for ROS 2 Jazzy.",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            "forecaster = occ_forecast_ros.ros.node:main",
            "occ-forecast = occ_forecast_ros.cli:main",
        ],
    },
)
