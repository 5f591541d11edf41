from setuptools import setup

package_name = "fb_system_tests"

setup(
    name=package_name,
    version="0.1.0",
    packages=[package_name],
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml"]),
    ],
    install_requires=["setuptools"],
    extras_require={"test": ["pytest"]},
    zip_safe=True,
    maintainer="fb developers",
    maintainer_email="fb@example.org",
    description="System tests of fb across packages and processes.",
    license="Apache-2.0",
)
