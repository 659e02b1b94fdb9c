"""A fast CDR encoding of ``nav_msgs/OccupancyGrid``: the map is hundreds of thousands of cells,
which ``mcap-ros2-support``'s general encoder writes one at a time (150 ms for a 1 cm map,
long enough to stall the event loop that drives the robot); this writes the cells in one copy.

CDR as ROS 2 writes it (XCDR1, little endian): a 4-byte encapsulation header, then the fields
in order, each aligned to its own size counted from after the header. The tests compare the
bytes with the general encoder's.
"""

from __future__ import annotations

import struct
from typing import Any

import numpy as np

__all__ = ["encode_occupancy_grid"]

ENCAPSULATION = b"\x00\x01\x00\x00"  # CDR, little endian


class _Out:
    def __init__(self) -> None:
        self.parts: list[bytes] = []
        self.size = 0

    def put(self, fmt: str, *values: Any) -> None:
        packed = struct.pack("<" + fmt, *values)
        self.align(struct.calcsize(fmt[0]) if fmt[0] != "s" else 1)
        self.raw(packed)

    def align(self, width: int) -> None:
        pad = -self.size % width
        if pad:
            self.raw(bytes(pad))

    def raw(self, data: bytes) -> None:
        self.parts.append(data)
        self.size += len(data)

    def string(self, text: str) -> None:
        data = text.encode() + b"\x00"
        self.put("I", len(data))
        self.raw(data)


def encode_occupancy_grid(message: dict[str, Any]) -> bytes:
    """The CDR bytes of an OccupancyGrid given as the recorder builds it (``data`` an int8 array
    or a sequence of ints)."""
    out = _Out()
    header, info = message["header"], message["info"]
    out.put("iI", header["stamp"]["sec"], header["stamp"]["nanosec"])
    out.string(header["frame_id"])
    out.put("iI", info["map_load_time"]["sec"], info["map_load_time"]["nanosec"])
    out.put("f", info["resolution"])
    out.put("II", info["width"], info["height"])
    position, orientation = info["origin"]["position"], info["origin"]["orientation"]
    out.put("ddd", position["x"], position["y"], position["z"])
    out.put("dddd", orientation["x"], orientation["y"], orientation["z"], orientation["w"])
    cells = np.ascontiguousarray(message["data"], dtype=np.int8)
    out.put("I", cells.size)
    out.raw(cells.tobytes())
    return ENCAPSULATION + b"".join(out.parts)
