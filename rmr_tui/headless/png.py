"""A PNG file from an RGB array, with zlib and struct alone (no imaging library needed).

PNG: the signature, then chunks (length, type, data, CRC-32 of type and data): IHDR (size,
8 bits per channel, colour type 2 = RGB), IDAT (the zlib-compressed rows, each behind a
filter byte, 0 = none) and IEND. See the PNG specification, section 5 and 11.
"""

from __future__ import annotations

import os
import struct
import tempfile
import zlib
from pathlib import Path

import numpy as np

__all__ = ["png_bytes", "write_png", "PNG_SIGNATURE"]

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
BIT_DEPTH = 8
COLOUR_TYPE_RGB = 2
FILTER_NONE = 0
COMPRESSION_LEVEL = 9  # maps are flat colour: compression is cheap and good


def _chunk(kind: bytes, data: bytes) -> bytes:
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)


def png_bytes(rgb: np.ndarray) -> bytes:
    """The PNG of an (H, W, 3) uint8 array, row 0 at the top."""
    if rgb.ndim != 3 or rgb.shape[2] != 3 or rgb.dtype != np.uint8:
        raise ValueError(f"need an (H, W, 3) uint8 array, got {rgb.shape} {rgb.dtype}")
    height, width, _ = rgb.shape
    rows = np.empty((height, 1 + 3 * width), dtype=np.uint8)
    rows[:, 0] = FILTER_NONE
    rows[:, 1:] = rgb.reshape(height, 3 * width)
    header = struct.pack(">IIBBBBB", width, height, BIT_DEPTH, COLOUR_TYPE_RGB, 0, 0, 0)
    return (PNG_SIGNATURE + _chunk(b"IHDR", header) + _chunk(b"IDAT", zlib.compress(rows.tobytes(), COMPRESSION_LEVEL))
            + _chunk(b"IEND", b""))


def write_png(path: Path, rgb: np.ndarray) -> None:
    """Write ``rgb`` to ``path`` through a temporary file and a rename: never half a picture."""
    data = png_bytes(rgb)
    handle, temporary = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(handle, "wb") as out:
            out.write(data)
        os.replace(temporary, path)
    except BaseException:
        Path(temporary).unlink(missing_ok=True)
        raise
