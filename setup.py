"""ament_python package: builds with colcon on a full ROS 2 install and with pip in a venv."""
from glob import glob

from setuptools import find_packages, setup

package_name = "parafoil_sim_ros"

setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test", "test.*"]),
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml"]),
        ("share/" + package_name + "/config", glob("config/*.yaml")),
        ("share/" + package_name + "/config/canopies", glob("config/canopies/*.yaml")),
        ("share/" + package_name + "/config/scenarios", glob("config/scenarios/*.yaml")),
    ],
    install_requires=["setuptools"],
    zip_safe=False,
    maintainer="parafoil_sim_ros developers",
    maintainer_email="parafoil-sim@example.invalid",
    description="Live 6-DOF ram-air parachute physics backend for a ROS 2 training simulator.",
    license="Apache-2.0",
    tests_require=["pytest"],
    entry_points={
        "console_scripts": [
            "parafoil-sim = parafoil_sim_ros.node:main",
            "parafoil-sim-run = parafoil_sim_ros.run_scenario:main",
            "parafoil-console = parafoil_sim_ros.console:main",
            "parafoil-bag-recover = parafoil_sim_ros.bags.tools:recover_main",
            "parafoil-replay = parafoil_sim_ros.bags.tools:replay_main",
            "parafoil-resim = parafoil_sim_ros.bags.tools:resim_main",
            "parafoil-plot = parafoil_sim_ros.bags.tools:plot_main",
        ],
    },
)
