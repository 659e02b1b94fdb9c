"""The front door: which format a file is, and ``load_map`` / ``save_map`` for all of them.

The course world and the seed's map are both ``.txt`` in the wild, so a ``.txt`` file is told
apart by its content, never by its name. Every reader raises only MapFormatError (a bad
file, out of bounds included) or OSError (a file that cannot be read).
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Literal

from rmr_algos.grid import DEFAULT_RESOLUTION_M, OccupancyGrid
from rmr_algos.map_limits import check_coordinate, check_extent, check_resolution, fail
from rmr_algos.mapio.fileio import leftover_temps, open_regular, read_text_file, write_atomic
from rmr_algos.mapio.pair import PGM_SUFFIX, read_pair, save_pair
from rmr_algos.mapio.pgm import PGM_MAGICS, grid_from_pixels, parse_pgm
from rmr_algos.mapio.seed import SEED_COMMENTS, Unlisted, format_seed_map, parse_seed_map
from rmr_algos.mapio.tokens import strip_comment
from rmr_algos.mapio.world import parse_polygon_world
from rmr_algos.raster import rasterise_world

__all__ = ["Format", "detect_format", "load_map", "save_map", "check_save_target", "files_written",
           "SUPPORTED_SAVE_EXTENSIONS"]

Format = Literal["world", "seedmap", "pgm-yaml"]

SNIFF_BYTES = 4096
YAML_SUFFIXES = (".yaml", ".yml")
SEED_SUFFIX = ".txt"
SUPPORTED_SAVE_EXTENSIONS = (SEED_SUFFIX, *YAML_SUFFIXES, PGM_SUFFIX)
_WORLD_LINE = re.compile(r"[-+]?\d+\s*\[")
_SEED_HEADER = re.compile(r"[-+0-9.eE\s,]+")
_YAML_KEY = re.compile(r"[A-Za-z_][\w.-]*\s*:(\s|$)")


def _sniff_text(head: str) -> Format | None:
    for raw in head.splitlines():
        line = strip_comment(raw, SEED_COMMENTS)
        if not line:
            continue
        if _WORLD_LINE.match(line):
            return "world"
        if line.startswith("[") or _SEED_HEADER.fullmatch(line):
            return "seedmap"
        if _YAML_KEY.match(line):
            return "pgm-yaml"
        return None
    return None


def detect_format(path: str | Path) -> Format:
    """Which reader a file needs: ``.yaml``/``.yml``/``.pgm`` by name, anything else
    (``.txt`` above all) by its content."""
    path = Path(path)
    if path.suffix.lower() in (*YAML_SUFFIXES, PGM_SUFFIX):
        return "pgm-yaml"
    with open_regular(path) as fh:
        head = fh.read(SNIFF_BYTES)
    if head[:2] in PGM_MAGICS:
        return "pgm-yaml"
    found = _sniff_text(head.decode("utf-8-sig", errors="replace"))
    if found is None:
        raise fail(str(path), None, "not a map: expected a course world (N [x,y] ...), a seed "
                                    "map (centre_x centre_y width height), or a map_server YAML")
    return found


def load_map(path: str | Path, resolution: float | None = None, *,
             unlisted: Unlisted = "unknown") -> OccupancyGrid:
    """Read a map in any supported format.

    ``resolution`` rasterises a world (default 0.05 m) and overrides a seed map's header; a
    map_server image keeps its own. ``unlisted`` says what a seed map's unlisted cells are.
    """
    path = Path(path)
    if resolution is not None:
        check_resolution(resolution, str(path))
    fmt = detect_format(path)
    if fmt == "world":
        polygons = parse_polygon_world(read_text_file(path), str(path))
        return rasterise_world(polygons, resolution or DEFAULT_RESOLUTION_M, str(path))
    if fmt == "seedmap":
        return parse_seed_map(read_text_file(path), str(path), resolution, unlisted)
    return _load_map_server(path)


def _load_map_server(path: Path) -> OccupancyGrid:
    if path.suffix.lower() in YAML_SUFFIXES:
        yaml_path = path
    elif path.suffix.lower() == PGM_SUFFIX:
        yaml_path = _yaml_beside(path)
    else:
        raise fail(str(path), None, "a bare PGM needs a .pgm name with its .yaml beside it")
    meta, image, data = read_pair(yaml_path)
    pixels = parse_pgm(data, str(image))
    height, width = pixels.shape
    x, y = meta.origin[:2]
    check_extent(width * meta.resolution, height * meta.resolution, str(yaml_path), None,
                 f"the map ({width} x {height} pixels of {meta.resolution:g} m)")
    check_coordinate(x + width * meta.resolution, y + height * meta.resolution, str(yaml_path),
                     None, "the map's far corner")
    return grid_from_pixels(pixels, meta)


def _yaml_beside(pgm: Path) -> Path:
    for suffix in YAML_SUFFIXES:
        candidate = pgm.with_suffix(suffix)
        if candidate.exists() or leftover_temps(candidate):  # or a first save cut short
            return candidate
    raise fail(str(pgm), None, f"no {pgm.stem}.yaml beside the image (map_server needs its "
                               f"resolution and origin)")


def save_map(grid: OccupancyGrid, path: str | Path) -> list[Path]:
    """Write a map, format by extension; returns the files written.

    ``.txt`` is the seed's text map; ``.yaml``/``.yml`` and ``.pgm`` write both the image and
    the YAML (same stem, side by side), as a pair (``pair``). Every file goes to a temporary
    name first and is renamed into place; a failure leaves the old files and no temporary.
    """
    path = check_save_target(path)
    suffix = path.suffix.lower()
    if suffix == SEED_SUFFIX:
        write_atomic({path: format_seed_map(grid).encode("utf-8")})
        return [path]
    yaml_path, pgm_path = files_written(path)
    return save_pair(grid, yaml_path, pgm_path)


def files_written(path: str | Path) -> list[Path]:
    """The files ``save_map(grid, path)`` writes: a YAML and PGM pair for either half."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix == SEED_SUFFIX:
        return [path]
    yaml_path = path if suffix in YAML_SUFFIXES else path.with_suffix(YAML_SUFFIXES[0])
    return [yaml_path, path.with_suffix(PGM_SUFFIX)]


def check_save_target(path: str | Path) -> Path:
    """``path`` if a map can be saved there: a known extension and a directory that exists.
    Checked before a long run too, so a typo never costs the map the run builds."""
    path = Path(path)
    if path.suffix.lower() not in (SEED_SUFFIX, *YAML_SUFFIXES, PGM_SUFFIX):
        raise fail(str(path), None, f"cannot save a map as {path.suffix or 'a file without extension'!r}: "
                                    f"use one of {', '.join(SUPPORTED_SAVE_EXTENSIONS)}")
    directory = path.parent if str(path.parent) else Path(".")
    if not directory.is_dir():
        raise fail(str(path), None, f"cannot save a map there: no directory {str(directory)!r}")
    return path
