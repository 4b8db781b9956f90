"""``pyproject.toml``: OMPL only where its wheels exist, all else everywhere, tested Pythons."""

from __future__ import annotations

import ast
import re
import tomllib

import pytest
from conftest import REPO
from packaging.requirements import Requirement
from packaging.specifiers import SpecifierSet

from rmp._ompl import TRRT_PLATFORMS

PROJECT = tomllib.loads((REPO / "pyproject.toml").read_text())["project"]
REQUIREMENTS = {Requirement(text).name: Requirement(text) for text in PROJECT["dependencies"]}


def _env(sys_platform: str, machine: str, python: str) -> dict[str, str]:
    return {"sys_platform": sys_platform, "platform_machine": machine, "python_version": python}


#: (sys_platform, platform_machine) of the platforms a robot programmer or CI may use.
PLATFORMS = [
    ("linux", "x86_64"),
    ("linux", "aarch64"),
    ("win32", "AMD64"),
    ("win32", "ARM64"),
    ("darwin", "arm64"),
    ("darwin", "x86_64"),
]


@pytest.mark.parametrize(("sys_platform", "machine"), PLATFORMS)
@pytest.mark.parametrize("python", ["3.10", "3.11", "3.12", "3.13"])
def test_ompl_is_required_exactly_where_its_wheels_exist(sys_platform, machine, python):
    marker = REQUIREMENTS["ompl"].marker
    assert marker is not None, "ompl needs an environment marker"
    wanted = sys_platform == "linux" and python in ("3.10", "3.11", "3.12")
    assert marker.evaluate(_env(sys_platform, machine, python)) is wanted
    assert str(REQUIREMENTS["ompl"].specifier) == "==1.7.0"


def test_the_notice_names_the_pythons_the_marker_allows():
    lo, hi = re.search(r"CPython 3\.(\d+)-3\.(\d+)", TRRT_PLATFORMS).groups()
    marker = REQUIREMENTS["ompl"].marker
    for minor in range(int(lo), int(hi) + 2):
        allowed = marker.evaluate(_env("linux", "x86_64", f"3.{minor}"))
        assert allowed is (minor <= int(hi)), minor
    assert "x86_64" in TRRT_PLATFORMS and "aarch64" in TRRT_PLATFORMS


def test_ompl_imports_exactly_where_the_marker_installs_it():
    """Where pip installs OMPL, T-RRT must be available (so its tests are not silently skipped)."""
    from rmp import _ompl

    assert _ompl.AVAILABLE is REQUIREMENTS["ompl"].marker.evaluate(), _ompl.UNAVAILABLE_REASON
    if _ompl.AVAILABLE:
        assert _ompl.UNAVAILABLE_REASON == "" and hasattr(_ompl.geometric, "TRRT")


def test_every_other_dependency_installs_everywhere():
    others = {name: req for name, req in REQUIREMENTS.items() if name != "ompl"}
    assert set(others) == {"numpy", "typer", "lxml", "rich", "matplotlib", "python-fcl"}
    assert all(req.marker is None for req in others.values())


def test_trimesh_and_scipy_are_only_for_the_tests():
    test_extra = {Requirement(text).name for text in PROJECT["optional-dependencies"]["test"]}
    assert {"trimesh", "scipy"} <= test_extra and not {"trimesh", "scipy"} & set(REQUIREMENTS)
    for path in (REPO / "src").rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            names = [a.name for a in node.names] if isinstance(node, ast.Import) else []
            names += [node.module or ""] if isinstance(node, ast.ImportFrom) else []
            assert not {n.split(".")[0] for n in names} & {"trimesh", "scipy"}, path


def test_requires_python_is_the_tested_range():
    spec = SpecifierSet(PROJECT["requires-python"])
    assert [v for v in ("3.10", "3.11", "3.12", "3.13", "3.14") if spec.contains(v)] == [
        "3.11",
        "3.12",
        "3.13",
    ]
    classified = {c.rsplit(":: ", 1)[1] for c in PROJECT["classifiers"] if "Python :: 3." in c}
    assert classified == {"3.11", "3.12", "3.13"}
