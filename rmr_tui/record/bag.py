"""A rosbag2 bag with MCAP storage, written as it goes: ``metadata.yaml`` and ``.mcap`` files.

Written with the ``mcap`` and ``mcap-ros2-support`` libraries (MCAP's own, which encode CDR
from the message definitions in ``msgdefs``): ``ros2 bag info/play``, Foxglove and the
``rosbags`` library open the result. These rather than ``rosbags``' own writer: they stream,
and they leave ``rosbags`` to the tests as an independent reader.

A file is finished (its summary and footer written) and a new one begun every
``SPLIT_EVERY_S`` of recording, as ``ros2 bag record --max-bag-duration`` splits a bag, and
the metadata is rewritten whole (a temporary file renamed over the old one) naming the
finished files only. So a bag cut off by a killed process or a full disk still opens, with
everything up to its last finished file; ``close()`` finishes the last one. A write that fails
(the disk full, the drive gone) ends the recording with ``failed`` saying why; the caller
goes on without it.
"""

from __future__ import annotations

import contextlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO, Any

import yaml
from mcap.records import Schema
from mcap_ros2.writer import Writer

from rmr_algos.mapio.fileio import write_atomic
from rmr_tui.record.cdr import encode_occupancy_grid
from rmr_tui.record.msgdefs import MSGDEFS

__all__ = ["BagWriter", "BagError", "METADATA_FILE", "ROSBAG2_VERSION", "SPLIT_EVERY_S"]

FAST_ENCODERS = {"nav_msgs/msg/OccupancyGrid": encode_occupancy_grid}  # see cdr

METADATA_FILE = "metadata.yaml"
ROSBAG2_VERSION = 5  # ROS 2 Humble's metadata layout (rosbags and later ROS 2 read it too)
SPLIT_EVERY_S = 10.0  # a killed process loses at most the last this much
NS_PER_S = 1_000_000_000


class _Writer(Writer):
    """mcap-ros2-support's writer, with our encoder for the types whose arrays are large: its
    encoders are kept per schema (``_encoders``, filled on first use), so ours is put there
    when the schema is registered (mcap-ros2-support is pinned below 0.7 for it)."""

    def register_msgdef(self, datatype: str, msgdef_text: str) -> Schema:
        schema = super().register_msgdef(datatype, msgdef_text)
        fast = FAST_ENCODERS.get(datatype)
        if fast is not None:
            self._encoders[schema.id] = fast
        return schema


class BagError(OSError):
    """The bag cannot be started (its directory exists, cannot be made): one line, which the
    command line reports as it reports any file it cannot use (exit 2)."""


@dataclass
class _File:
    """One finished (or the current) file of the bag, and what it holds."""

    name: str
    first_ns: int | None = None
    last_ns: int = 0
    counts: dict[str, int] = field(default_factory=dict)

    def took(self, topic: str, t_ns: int) -> None:
        self.counts[topic] = self.counts.get(topic, 0) + 1
        self.first_ns = t_ns if self.first_ns is None else min(self.first_ns, t_ns)
        self.last_ns = max(self.last_ns, t_ns)


@dataclass
class BagWriter:
    """Messages go in with ``write(topic, type, message, t_ns)``; ``close()`` ends the bag."""

    directory: Path
    failed: str = ""  # why writing stopped, or ""
    closed: bool = False
    _types: dict[str, str] = field(default_factory=dict)  # topic -> message type, in order of first use
    _done: list[_File] = field(default_factory=list)
    _current: _File | None = None
    _file: IO[bytes] | None = None
    _writer: Writer | None = None
    _schemas: dict[str, Schema] = field(default_factory=dict)  # of the current file

    @classmethod
    def create(cls, directory: str | Path) -> BagWriter:
        """A new bag in ``directory``, which must not exist yet (as ``ros2 bag record -o``)."""
        path = Path(directory)
        if path.exists():
            raise BagError(f"{path}: already exists; a recording needs a new directory")
        try:
            path.mkdir(parents=True)
            bag = cls(path)
            bag._write_metadata()
            bag._begin_file()
        except OSError as error:
            raise BagError(f"{path}: cannot record there: {error.strerror or error}") from None
        return bag

    @property
    def files(self) -> list[Path]:
        """The bag's files so far, the current one last."""
        names = [f.name for f in self._done] + ([self._current.name] if self._current is not None else [])
        return [self.directory / name for name in names]

    @property
    def counts(self) -> dict[str, int]:
        """Messages per topic so far."""
        totals: dict[str, int] = {}
        for part in [*self._done, *([self._current] if self._current is not None else [])]:
            for topic, n in part.counts.items():
                totals[topic] = totals.get(topic, 0) + n
        return totals

    def write(self, topic: str, msgtype: str, message: dict[str, Any], t_ns: int) -> bool:
        """Add one message; False once writing has failed or the bag is closed."""
        if self.failed or self.closed or self._writer is None or self._current is None:
            return False
        try:
            first = self._current.first_ns
            if first is not None and t_ns - first >= SPLIT_EVERY_S * NS_PER_S:
                self._finish_file()
                self._begin_file()
            assert self._writer is not None and self._current is not None
            schema = self._schemas.get(msgtype)
            if schema is None:
                schema = self._schemas[msgtype] = self._writer.register_msgdef(msgtype, MSGDEFS[msgtype])
            self._types.setdefault(topic, msgtype)
            self._writer.write_message(topic, schema, message, log_time=t_ns, publish_time=t_ns)
            self._current.took(topic, t_ns)
        except OSError as error:
            self._fail(error)
            return False
        return True

    def close(self) -> None:
        """Finish the last file and write the final metadata."""
        if self.closed:
            return
        self.closed = True
        if self.failed:
            return
        try:
            self._finish_file()
        except OSError as error:
            self._fail(error)

    def abandon(self, why: str) -> None:
        """Stop writing (a fault outside the disk's: the caller says what); the finished files
        stay named in the metadata."""
        if not self.failed:
            self.failed = why
            self._close_file()

    def _begin_file(self) -> None:
        self._current = _File(f"{self.directory.name}_{len(self._done)}.mcap")
        self._file = open(self.directory / self._current.name, "wb")  # noqa: SIM115 - closed by _close_file
        self._writer = _Writer(self._file)
        self._schemas = {}

    def _close_file(self) -> None:
        file = self._file
        self._current, self._writer, self._file = None, None, None
        if file is not None:
            with contextlib.suppress(OSError):  # the disk that failed the write may fail this too
                file.close()

    def _finish_file(self) -> None:
        """Footer the current file and name it in the metadata (an empty one is dropped)."""
        current, writer, file = self._current, self._writer, self._file
        self._current, self._writer, self._file = None, None, None
        try:
            if writer is not None:
                writer.finish()  # type: ignore[no-untyped-call]
        finally:
            if file is not None:
                file.close()
        if current is not None:
            if current.first_ns is None:
                (self.directory / current.name).unlink(missing_ok=True)
            else:
                self._done.append(current)
        self._write_metadata()

    def _fail(self, error: OSError) -> None:
        self.failed = f"recording to {self.directory} stopped: {error.strerror or error}"
        self._close_file()

    def _write_metadata(self) -> None:
        """The finished files' metadata, whole, in place of the last."""
        starts = [f.first_ns for f in self._done if f.first_ns is not None]
        first = min(starts) if starts else 0
        last = max((f.last_ns for f in self._done), default=0)
        counts: dict[str, int] = {}
        for part in self._done:
            for topic, n in part.counts.items():
                counts[topic] = counts.get(topic, 0) + n
        info = {
            "version": ROSBAG2_VERSION,
            "storage_identifier": "mcap",
            "duration": {"nanoseconds": max(0, last - first)},
            "starting_time": {"nanoseconds_since_epoch": first},
            "message_count": sum(counts.values()),
            "topics_with_message_count": [
                {"topic_metadata": {"name": topic, "type": self._types[topic], "serialization_format": "cdr",
                                    "offered_qos_profiles": ""},
                 "message_count": n}
                for topic, n in counts.items()
            ],
            "compression_format": "",
            "compression_mode": "",
            "relative_file_paths": [f.name for f in self._done],
            "files": [{"path": f.name, "starting_time": {"nanoseconds_since_epoch": f.first_ns or 0},
                       "duration": {"nanoseconds": max(0, f.last_ns - (f.first_ns or 0))},
                       "message_count": sum(f.counts.values())} for f in self._done],
        }
        text = yaml.safe_dump({"rosbag2_bagfile_information": info}, sort_keys=False)
        write_atomic({self.directory / METADATA_FILE: text.encode()})  # MapSaveError is an OSError
