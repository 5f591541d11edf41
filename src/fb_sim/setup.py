from glob import glob

from setuptools import find_packages, setup

package_name = "fb_sim"

setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    package_data={package_name: ["config/*.yaml"]},
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml", "README.md"]),
        ("share/" + package_name + "/config", glob(package_name + "/config/*.yaml")),
    ],
    install_requires=["setuptools"],
    extras_require={"test": ["pytest"]},
    zip_safe=True,
    maintainer="fb developers",
    maintainer_email="fb@example.org",
    description=open("package.xml").read().split("<description>")[1].split("</description>")[0],
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            "sim = fb_sim.nodes.sim:main",
            "acceptance = fb_sim.acceptance_cli:main",
            "families = fb_sim.families_cli:main",
            "monitor = fb_sim.nodes.monitor:main",
        ]
    },
)
