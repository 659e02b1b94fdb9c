"""Map files in and out: the course's polygon world, the seed's text map, ROS map_server.

The one place in ``rmr_algos`` that touches files. One module per job:

- ``world``: the course simulator's polygon world (read);
- ``seed``: the seed's text map (read and write);
- ``mapyaml`` and ``pgm``: ROS map_server's YAML and image; ``pair``: both saved and read as
  a pair that belongs together (a checksum in the YAML, roll forward of an interrupted save);
- ``fileio``: reads capped in size, atomic writes; ``formats``: format sniffing and the
  ``load_map`` / ``save_map`` front door.

Rasterising a world is ``rmr_algos.raster``; the bounds every file must keep and
``MapFormatError`` are ``rmr_algos.map_limits``. The formats are in ``docs/map-formats.md``.
"""

from __future__ import annotations

from rmr_algos.map_limits import MapFormatError
from rmr_algos.mapio.fileio import MapSaveError, read_text_file
from rmr_algos.mapio.formats import (
    SUPPORTED_SAVE_EXTENSIONS,
    Format,
    check_save_target,
    detect_format,
    files_written,
    load_map,
    save_map,
)
from rmr_algos.mapio.mapyaml import MapYaml, format_map_yaml, parse_map_yaml
from rmr_algos.mapio.pgm import encode_pgm, grid_from_pixels, parse_pgm, pixels_from_grid
from rmr_algos.mapio.seed import Unlisted, format_seed_map, parse_seed_map
from rmr_algos.mapio.world import parse_polygon_world
from rmr_algos.raster import rasterise_world

__all__ = [
    "MapFormatError", "MapSaveError", "MapYaml", "Format", "Unlisted", "detect_format", "load_map",
    "save_map", "check_save_target", "files_written", "parse_polygon_world", "rasterise_world", "parse_seed_map",
    "format_seed_map",
    "parse_map_yaml", "format_map_yaml", "parse_pgm", "encode_pgm", "grid_from_pixels",
    "pixels_from_grid", "read_text_file", "SUPPORTED_SAVE_EXTENSIONS",
]
