"""`pip install .` (not editable) ships what the commands need: the maps (as the data
package sims.maps, so `run` on the default world works) and the console's stylesheet.
A wheel is built from a copy of the sources and run from where it unpacks."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import tomllib
import zipfile
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
SOURCES = ("rmr_tui", "rmr_algos", "sims", "maps")
BUILD_TIMEOUT_S = 300


def listed_packages() -> set[str]:
    return set(tomllib.loads((REPO / "pyproject.toml").read_text())["tool"]["setuptools"]["packages"])


def test_every_package_in_the_tree_is_listed() -> None:
    """The list replaces `packages.find`: a new package left off it would be missing from the wheel."""
    found = {".".join(init.parent.relative_to(REPO).parts) for top in ("rmr_tui", "rmr_algos", "sims")
             for init in (REPO / top).rglob("__init__.py")}
    assert found <= listed_packages(), found - listed_packages()


@pytest.fixture(scope="module")
def wheel(tmp_path_factory: pytest.TempPathFactory) -> Path:
    source = tmp_path_factory.mktemp("source")
    for name in SOURCES:
        shutil.copytree(REPO / name, source / name, ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
    for name in ("pyproject.toml", "README.md"):
        shutil.copy(REPO / name, source / name)
    out = tmp_path_factory.mktemp("wheel")
    done = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--quiet", "-w", str(out), str(source)],
                          capture_output=True, text=True, timeout=BUILD_TIMEOUT_S)
    assert done.returncode == 0, done.stderr
    (built,) = out.glob("rmr_tui-*.whl")
    return built


def test_the_wheel_holds_the_maps_and_the_stylesheet(wheel: Path) -> None:
    names = set(zipfile.ZipFile(wheel).namelist())
    for shipped in ("sims/maps/arena.txt", "sims/maps/arena-incomplete.txt", "sims/maps/arena-5cm.yaml",
                    "sims/maps/arena-5cm.pgm", "sims/maps/competition-pairs.txt", "sims/maps/worlds/door-open.txt",
                    "sims/maps/generated-example/000/world.txt", "rmr_tui/ui/app.tcss"):
        assert shipped in names, shipped


def test_run_on_the_default_world_from_the_installed_copy(wheel: Path, tmp_path: Path) -> None:
    site = tmp_path / "site"
    zipfile.ZipFile(wheel).extractall(site)
    elsewhere = tmp_path / "elsewhere"  # no maps/ here or above: only the wheel's copy can serve
    elsewhere.mkdir()
    env = dict(os.environ, PYTHONPATH=str(site))
    where = subprocess.run([sys.executable, "-c", "import sims.world as w; print(w.__file__, w.DEFAULT_WORLD)"],
                           cwd=elsewhere, env=env, capture_output=True, text=True, timeout=60)
    module, world = where.stdout.split()
    assert module.startswith(str(site)) and world == str(site / "sims" / "maps" / "arena.txt"), where
    done = subprocess.run([sys.executable, "-m", "rmr_tui", "run", "--goal", "1.5,0.5", "--json"], cwd=elsewhere,
                          env=env, capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout)["reached"]
