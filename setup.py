"""ament_python package swarm_topo_ros (also installable with plain pip)."""
from glob import glob

from setuptools import find_packages, setup

PACKAGE = "swarm_topo_ros"

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(include=[PACKAGE, f"{PACKAGE}.*"]),
    package_data={PACKAGE: ["data/*"]},
    data_files=[
        ("share/ament_index/resource_index/packages", [f"resource/{PACKAGE}"]),
        (f"share/{PACKAGE}", ["package.xml"]),
        (f"share/{PACKAGE}/launch_scripts", glob("launch_scripts/*.py")),
    ],
    python_requires=">=3.10",
    install_requires=["numpy", "scipy", "shapely>=2.0", "gudhi", "ripser", "matplotlib", "rosbags", "pyyaml"],
    zip_safe=True,
    maintainer="swarm_topo_ros developers",
    maintainer_email="dev@swarm-topo.invalid",
    description="Topological mapping from encounter events of an emulated biobot swarm, on ROS 2 Jazzy.",
    license="Apache-2.0",
    tests_require=["pytest"],
    entry_points={
        "console_scripts": [
            "swarm-topo = swarm_topo_ros.cli:main",
            "emulator = swarm_topo_ros.nodes.emulator:main",
            "base_station = swarm_topo_ros.nodes.base_station:main",
            "controller = swarm_topo_ros.nodes.controller:main",
            "adaptive_controller = swarm_topo_ros.nodes.adaptive_controller:main",
            "recorder = swarm_topo_ros.nodes.recorder:main",
        ],
    },
)
