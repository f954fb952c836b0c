"""ament_python package rail_safety: the stage libraries, the ROS 2 layer (rail_ros) and the CLI (rail_cli)."""
from glob import glob

from setuptools import find_packages, setup

PACKAGE = "rail_safety"

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(include=["rail_core*", "rail_ltd*", "rail_mb*", "rail_twin*", "rail_assess*", "rail_campaign*", "rail_ros*", "rail_cli*"]),
    package_data={"": ["data/*.yaml", "data/*.csv", "data/models/*/*.json", "data/models/*/*.npz",
                      "data/models/*.parquet"]},
    data_files=[
        ("share/ament_index/resource_index/packages", [f"resource/{PACKAGE}"]),
        (f"share/{PACKAGE}", ["package.xml"]),
        (f"share/{PACKAGE}/scenarios", glob("scenarios/*.yaml")),
    ],
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="rail_safety developers",
    maintainer_email="dev@rail-safety.invalid",
    description="Freight-train derailment risk under emergency braking (LTD, MB, twins, IRS 40421, EN 14363).",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            "rail-safety = rail_cli:main",
            "ltd_node = rail_ros.nodes.ltd_node:main",
            "assess_node = rail_ros.nodes.assess_node:main",
            "twin_node = rail_ros.nodes.twin_node:main",
            "mb_node = rail_ros.nodes.mb_node:main",
            "campaign_node = rail_ros.nodes.campaign_node:main",
        ],
    },
)
