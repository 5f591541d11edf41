"""Every Python package of the workspace declares, in its package.xml, every dependency its
modules import, under the rosdep key `rosdep install` resolves: run-time imports (the package's
own modules) as <exec_depend> or <depend>, test imports (its test/ directory) as one of those or
<test_depend>, the workspace's own packages as <depend>. Imports are read with `ast` from the
source (lazy imports inside functions included); the standard library is sys.stdlib_module_names.
"""

from __future__ import annotations

import ast
import sys
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import pytest
from ament_index_python.packages import get_packages_with_prefixes

from fb_system_tests.processes import REPO_ROOT

# Third-party modules -> rosdep keys (rosdistro's rosdep/python.yaml): a system package's key
# where rosdistro has one, else the `python3-NAME-pip` convention of rosdistro's CONTRIBUTING.md.
THIRD_PARTY_KEYS = {
    "numpy": "python3-numpy",
    "yaml": "python3-yaml",  # PyYAML
    "numba": "python3-numba",
    "llvmlite": "python3-numba",  # numba's own code generator, installed with it; no key
    "matplotlib": "python3-matplotlib",
    "scipy": "python3-scipy",
    "tqdm": "python3-tqdm",
    "rosbags": "python3-rosbags-pip",
    "mcap_ros2": "mcap-ros2-support",  # rosdistro's key (pip mcap-ros2-support, with mcap)
    "dask": "python3-dask",
    "distributed": "python3-distributed",
    "foxglove": "python3-foxglove-sdk-pip",  # PyPI foxglove-sdk: the pip convention's name
    "pytest": "python3-pytest",
    "hypothesis": "python3-hypothesis",
    "pymoo": "python3-pymoo-pip",  # not in rosdistro yet: the pip convention's name
    "deap": "python-deap-pip",  # rosdistro's key (legacy python- prefix)
}
# ROS packages imported where a full ROS 2 install has them but the pip set-up does not.
ROS_PACKAGES_OFF_PYPI = {"tf2_msgs"}
RUN_TIME = ("depend", "exec_depend")
TEST_TIME = ("depend", "exec_depend", "test_depend")


@dataclass(frozen=True)
class Import:
    module: str  # the top-level name
    path: Path
    line: int

    def where(self) -> str:
        path = (
            self.path.relative_to(REPO_ROOT) if self.path.is_relative_to(REPO_ROOT) else self.path
        )
        return f"{path}:{self.line}"


@dataclass(frozen=True)
class Manifest:
    name: str
    directory: Path
    dependencies: dict[str, set[str]]  # tag -> keys

    @classmethod
    def read(cls, path: Path) -> Manifest:
        root = ET.parse(path).getroot()
        dependencies: dict[str, set[str]] = {}
        for element in root:
            if element.tag.endswith("depend") and element.text:
                dependencies.setdefault(element.tag, set()).add(element.text.strip())
        return cls(root.findtext("name").strip(), path.parent, dependencies)

    def declared(self, tags: tuple[str, ...]) -> set[str]:
        return set().union(*(self.dependencies.get(tag, set()) for tag in tags))

    @property
    def build_type(self) -> str:
        return ET.parse(self.directory / "package.xml").getroot().findtext("export/build_type")


def workspace_manifests() -> dict[str, Manifest]:
    paths = [*sorted((REPO_ROOT / "src").glob("*/package.xml")), REPO_ROOT / "tests/package.xml"]
    manifests = [Manifest.read(path) for path in paths]
    return {manifest.name: manifest for manifest in manifests}


def imports_of(directory: Path) -> list[Import]:
    """The absolute imports of every module under `directory` (relative ones are the package's
    own), by top-level name."""
    found = []
    for path in sorted(directory.rglob("*.py")):
        tree = ast.parse(path.read_text(encoding="utf-8"), str(path))
        for node in ast.walk(tree):
            if isinstance(node, ast.Import):
                names = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                names = [node.module]
            else:
                continue
            found += [Import(name.split(".")[0], path, node.lineno) for name in names]
    return found


def local_modules(directory: Path) -> set[str]:
    """Modules a test directory imports from itself (conftest, fixtures beside the tests)."""
    if not directory.is_dir():
        return set()
    return {path.stem for path in directory.glob("*.py")} | {
        path.name for path in directory.iterdir() if (path / "__init__.py").is_file()
    }


def undeclared(manifest: Manifest, own_packages: set[str], ros_packages: set[str]) -> list[str]:
    """What the package imports without declaring it, one line per module (at its first
    import); empty: everything is declared."""
    problems: dict[str, str] = {}
    test_dir = manifest.directory / "test"
    stages = [
        (imports_of(manifest.directory / manifest.name), RUN_TIME, set()),
        (imports_of(test_dir) if test_dir.is_dir() else [], TEST_TIME, local_modules(test_dir)),
    ]
    for found, tags, local in stages:
        for item in found:
            module = item.module
            if (
                module in problems
                or module in sys.stdlib_module_names
                or module == manifest.name
                or module in local
            ):
                continue
            if module in own_packages:
                key, allowed = module, ("depend",)
            elif module in THIRD_PARTY_KEYS:
                key, allowed = THIRD_PARTY_KEYS[module], tags
            elif module in ros_packages or module in ROS_PACKAGES_OFF_PYPI:
                key, allowed = module, tags
            else:
                problems[module] = (
                    f"{item.where()}: {module} is not the standard library, a "
                    "workspace or ROS package, nor mapped to a rosdep key in "
                    "THIRD_PARTY_KEYS"
                )
                continue
            if key not in manifest.declared(allowed):
                problems[module] = (
                    f"{item.where()}: imports {module}; declare "
                    f"<{allowed[-1]}>{key}</{allowed[-1]}>"
                )
    return list(problems.values())


MANIFESTS = workspace_manifests()
PYTHON_PACKAGES = sorted(name for name, m in MANIFESTS.items() if m.build_type == "ament_python")


@pytest.fixture(scope="module")
def ros_packages():
    return set(get_packages_with_prefixes()) - set(MANIFESTS)


def test_every_python_package_of_the_workspace_is_checked():
    assert {"fb_common", "fb_controller", "fb_sim", "fb_evolution", "fb_system_tests"} <= set(
        PYTHON_PACKAGES
    )


@pytest.mark.parametrize("package", PYTHON_PACKAGES)
def test_package_declares_every_dependency_it_imports(package, ros_packages):
    problems = undeclared(MANIFESTS[package], set(MANIFESTS), ros_packages)
    assert not problems, f"{package}/package.xml:\n" + "\n".join(problems)


def test_the_check_finds_what_is_not_declared(tmp_path, ros_packages):
    """A made-up package importing numpy lazily, fb_sim with the wrong tag, pymoo in a test
    and an unmapped module: each is reported; the declared ones are not."""
    package = tmp_path / "demo"
    (package / "demo").mkdir(parents=True)
    (package / "test").mkdir()
    (package / "package.xml").write_text(
        "<package format='3'><name>demo</name><exec_depend>fb_sim</exec_depend>"
        "<exec_depend>rclpy</exec_depend><test_depend>python3-pytest</test_depend>"
        "<export><build_type>ament_python</build_type></export></package>"
    )
    (package / "demo" / "__init__.py").write_text(
        "import json\nimport rclpy.node\nfrom . import sibling\nfrom demo import x\n"
        "from fb_sim.arena import load_arena\n\n\ndef lazy():\n    import numpy as np\n"
    )
    (package / "test" / "helpers.py").write_text("")
    (package / "test" / "test_demo.py").write_text(
        "import pytest\nimport helpers\nimport pymoo.core\nimport no_such_module_anywhere\n"
    )
    problems = undeclared(Manifest.read(package / "package.xml"), set(MANIFESTS), ros_packages)
    assert [p.split(": ", 1)[1] for p in sorted(problems)] == [
        "imports fb_sim; declare <depend>fb_sim</depend>",
        "imports numpy; declare <exec_depend>python3-numpy</exec_depend>",
        "imports pymoo; declare <test_depend>python3-pymoo-pip</test_depend>",
        "no_such_module_anywhere is not the standard library, a workspace or ROS package, nor "
        "mapped to a rosdep key in THIRD_PARTY_KEYS",
    ]
    assert f"{package / 'demo' / '__init__.py'}:9: imports numpy; declare" in "\n".join(problems)


# Keys of THIRD_PARTY_KEYS that rosdistro's rosdep/python.yaml defines (checked against
# ros/rosdistro as of 2026-08-22); the others must come from the project's own rosdep source.
ROSDISTRO_KEYS = {
    "python3-numpy",
    "python3-yaml",
    "python3-numba",
    "python3-matplotlib",
    "python3-scipy",
    "python3-tqdm",
    "python3-rosbags-pip",
    "mcap-ros2-support",
    "python3-pytest",
    "python3-hypothesis",
    "python-deap-pip",
}


def test_every_key_rosdistro_lacks_is_in_the_projects_rosdep_source():
    import yaml

    ours = yaml.safe_load((REPO_ROOT / "rosdep" / "fb.yaml").read_text())
    missing = set(THIRD_PARTY_KEYS.values()) - ROSDISTRO_KEYS
    assert missing == set(ours), (missing, set(ours))
    pip_names = {
        "python3-dask": "dask",
        "python3-distributed": "distributed",
        "python3-foxglove-sdk-pip": "foxglove-sdk",
        "python3-pymoo-pip": "pymoo",
    }
    lock = (REPO_ROOT / "requirements.lock").read_text().lower()
    for key, rules in ours.items():
        assert rules["*"]["pip"]["packages"] == [pip_names[key]]  # the PyPI name we pin
        assert f"\n{pip_names[key]}==" in lock, f"{pip_names[key]} is not pinned"
