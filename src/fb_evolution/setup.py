from glob import glob

from setuptools import find_packages, setup

package_name = "fb_evolution"

setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    package_data={package_name: ["config/*.yaml"]},
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml", "README.md"]),
        ("share/" + package_name + "/config", glob(package_name + "/config/*.yaml")),
        ("share/" + package_name + "/foxglove", glob("foxglove/*.json")),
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
            "evolve = fb_evolution.nodes.evolve:main",
            "replay = fb_evolution.nodes.replay:main",
            "report = fb_evolution.report:main",
            "library = fb_evolution.library_cli:main",
            "study = fb_evolution.nodes.study:main",
            "bridge = fb_evolution.nodes.bridge:main",
            "verify = fb_evolution.verify:main",
        ]
    },
)
