"""`rmr-tui map export FILE out.png`: the map as a PNG picture for reports (walls black, free
white, unknown grey, a planned path in blue from a green start to a red goal), read back here
with a decoder of our own (and with Pillow's, where it is installed)."""

from __future__ import annotations

import struct
import zlib
from pathlib import Path

import numpy as np
import pytest

from rmr_algos.grid import FREE, OCCUPIED, UNKNOWN, OccupancyGrid
from rmr_algos.mapio import save_map
from rmr_tui.cli import run
from rmr_tui.headless.map_image import FREE_RGB, GOAL_RGB, PATH_RGB, START_RGB, UNKNOWN_RGB, WALL_RGB

MAPS = Path(__file__).resolve().parents[1] / "maps"
ARENA = str(MAPS / "arena.txt")


def read_png(path: Path) -> np.ndarray:
    """An RGB PNG with unfiltered rows (what the writer makes), decoded by the book."""
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    at, chunks = 8, {}
    while at < len(data):
        (length,) = struct.unpack(">I", data[at:at + 4])
        kind, body = data[at + 4:at + 8], data[at + 8:at + 8 + length]
        (crc,) = struct.unpack(">I", data[at + 8 + length:at + 12 + length])
        assert crc == zlib.crc32(kind + body) & 0xFFFFFFFF, kind
        chunks[kind] = chunks.get(kind, b"") + body
        at += 12 + length
    width, height, depth, colour, _, _, _ = struct.unpack(">IIBBBBB", chunks[b"IHDR"])
    assert (depth, colour) == (8, 2) and b"IEND" in chunks
    rows = np.frombuffer(zlib.decompress(chunks[b"IDAT"]), dtype=np.uint8).reshape(height, 1 + 3 * width)
    assert not rows[:, 0].any()  # filter type 0 on every row
    return rows[:, 1:].reshape(height, width, 3)


def colour_at(image: np.ndarray, x: float, y: float, width_m: float, height_m: float,
              origin: tuple[float, float]) -> tuple[int, ...]:
    height, width, _ = image.shape
    col = int((x - origin[0]) / width_m * width)
    row = int((origin[1] + height_m - y) / height_m * height)
    return tuple(int(v) for v in image[row, col])


def test_the_arena_as_a_picture_with_a_path(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "arena.png"
    assert run(["map", "export", ARENA, str(out), "--start", "0.5,0.5,0", "--goal", "5.5,6.5"]) == 0
    assert "arena.png" in capsys.readouterr().out
    image = read_png(out)
    height, width, _ = image.shape
    assert 600 <= max(height, width) <= 1000
    # the arena's grid is 122 x 143 cells of 5 cm from (-0.05, -0.05)
    where = dict(width_m=6.1, height_m=7.15, origin=(-0.05, -0.05))
    assert colour_at(image, 3.01, 1.0, **where) == WALL_RGB  # the wall from the bottom edge at x = 3 m
    assert colour_at(image, 1.0, 1.0, **where) == FREE_RGB
    assert colour_at(image, 0.5, 0.5, **where) == START_RGB and colour_at(image, 5.5, 6.5, **where) == GOAL_RGB
    assert (image == PATH_RGB).all(axis=2).sum() > 500  # the path is drawn, about 8 m of it
    assert colour_at(image, 2.0, 6.0, **where) == FREE_RGB  # the north-west room, off the path


def test_walls_free_and_unknown_each_have_their_colour(tmp_path: Path) -> None:
    """A 3 x 3 map, one cell each state per row (row 0 at the bottom: south)."""
    states = np.array([[OCCUPIED, OCCUPIED, OCCUPIED], [FREE, FREE, FREE], [UNKNOWN, UNKNOWN, UNKNOWN]],
                      dtype=np.uint8)
    save_map(OccupancyGrid.from_states(states, 0.1, (0.0, 0.0)), tmp_path / "tiny.yaml")
    out = tmp_path / "tiny.png"
    assert run(["map", "export", str(tmp_path / "tiny.yaml"), str(out)]) == 0
    image = read_png(out)
    assert image.shape[0] == image.shape[1] and image.shape[0] % 3 == 0
    third = image.shape[0] // 3
    assert tuple(image[0, 0]) == UNKNOWN_RGB  # north up: the top row is the last grid row
    assert tuple(image[third, 0]) == FREE_RGB
    assert tuple(image[-1, -1]) == WALL_RGB


def test_pillow_reads_it_too(tmp_path: Path) -> None:
    image_module = pytest.importorskip("PIL.Image")
    out = tmp_path / "arena.png"
    assert run(["map", "export", ARENA, str(out)]) == 0
    with image_module.open(out) as picture:
        assert picture.mode == "RGB" and np.array_equal(np.asarray(picture), read_png(out))


@pytest.mark.parametrize("args, words", [
    (["OUT.jpg"], "writes a PNG picture"),
    (["OUT.png", "--start", "0.5,0.5"], "--start X,Y and --goal X,Y together"),
    (["OUT.png", "--start", "0.5,0.5", "--goal", "3.01,1.0"], "no path to draw"),
    (["EXISTS.png"], "--force to overwrite"),
    (["/no/such/dir/x.png"], "no directory"),
])
def test_bad_exports_are_one_line(args: list[str], words: str, tmp_path: Path,
                                  capsys: pytest.CaptureFixture[str]) -> None:
    (tmp_path / "EXISTS.png").write_bytes(b"keep")
    target, *rest = args
    path = target if target.startswith("/") else str(tmp_path / target)
    assert run(["map", "export", ARENA, path, *rest]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and words in err[0], err
    assert (tmp_path / "EXISTS.png").read_bytes() == b"keep"
    assert not (tmp_path / "OUT.png").exists() and not (tmp_path / "OUT.jpg").exists()
