"""Reading back what ``recorder`` wrote: the datagrams of a bag, in the order they happened.

Read with the ``mcap`` library's reader and ``mcap-ros2-support``'s decoder (the same
libraries that wrote it). The files are those ``metadata.yaml`` names (a bag cut off by a
killed process names only its finished ones), each read whole; anything that is not such a
bag is one line (``BagReadError``), never a traceback.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import yaml
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

from rmr_tui.link.transport import Direction, Stream
from rmr_tui.record.bag import METADATA_FILE

__all__ = ["BagReadError", "RecordedDatagram", "bag_files", "read_datagrams", "first_pose"]

DATAGRAMS_TOPIC = "/rmr/datagrams"
ODOM_TOPIC = "/odom"


class BagReadError(OSError):
    """Not a bag this console recorded (or one it cannot read): one line, exit 2."""


@dataclass(frozen=True)
class RecordedDatagram:
    session_s: float  # on the recording session's own clock
    stream: Stream
    direction: Direction
    data: bytes


def bag_files(directory: str | Path) -> list[Path]:
    """The bag's MCAP files, in order, as its metadata names them."""
    folder = Path(directory)
    meta = folder / METADATA_FILE
    try:
        info = yaml.safe_load(meta.read_text())["rosbag2_bagfile_information"]
        names = [str(name) for name in info["relative_file_paths"]]
    except FileNotFoundError:
        raise BagReadError(f"{folder}: not a bag (no {METADATA_FILE})") from None
    except (OSError, yaml.YAMLError, KeyError, TypeError) as error:
        raise BagReadError(f"{meta}: not a rosbag2 metadata file ({_first_line(error)})") from None
    files = [folder / Path(name).name for name in names]
    missing = [f.name for f in files if not f.is_file()]
    if missing:
        raise BagReadError(f"{folder}: the metadata names files that are not there: {', '.join(missing)}")
    return files


def read_datagrams(directory: str | Path) -> Iterator[RecordedDatagram]:
    """Every recorded datagram, both ways, in time order."""
    for path in bag_files(directory):
        try:
            with open(path, "rb") as stream:
                reader = make_reader(stream, decoder_factories=[DecoderFactory()])
                for _schema, _channel, _message, decoded in reader.iter_decoded_messages(topics=[DATAGRAMS_TOPIC]):
                    yield RecordedDatagram(float(decoded.session_s), decoded.stream, decoded.direction,
                                           bytes(decoded.data))
        except Exception as error:  # noqa: BLE001 - a damaged file: the libraries raise many kinds (zstd, struct)
            raise BagReadError(f"{path}: cannot be read as this console's recording ({_first_line(error)})") from None


def first_pose(directory: str | Path) -> tuple[float, float, float] | None:
    """(x, y, heading rad) of the first ``/odom``: where the recording session's odometry
    began (its first feedback moves nothing), the start a replay must take."""
    for path in bag_files(directory):
        try:
            with open(path, "rb") as stream:
                reader = make_reader(stream, decoder_factories=[DecoderFactory()])
                for _schema, _channel, _message, odom in reader.iter_decoded_messages(topics=[ODOM_TOPIC]):
                    pose = odom.pose.pose
                    q = pose.orientation
                    return float(pose.position.x), float(pose.position.y), 2.0 * math.atan2(q.z, q.w)
        except Exception as error:  # noqa: BLE001 - a damaged file: the libraries raise many kinds (zstd, struct)
            raise BagReadError(f"{path}: cannot be read as this console's recording ({_first_line(error)})") from None
    return None


def _first_line(error: BaseException) -> str:
    text = str(error).strip()
    return text.splitlines()[0] if text else type(error).__name__
