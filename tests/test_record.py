"""Recording as a ROS 2 bag (MCAP storage), read back with an independent reader (the
``rosbags`` library): the topics and their types, counts against what the session did, time
order, the datagrams exactly as they crossed the wire, ROS's conventions for the scan; a bag
cut off by a killed process still opens; a full disk ends the recording, not the run; and the
console's ^r starts and stops a bag."""

from __future__ import annotations

import asyncio
import json
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from rosbags.highlevel import AnyReader

from rmr_tui.brain.config import BrainConfig
from rmr_tui.cli import run
from rmr_tui.link.kobuki import decode_feedback
from rmr_tui.link.lidar import decode_scan
from rmr_tui.record import bag as bag_module
from rmr_tui.record.recorder import TOPICS, Recorder
from rmr_tui.ui.app import RmrApp
from rmr_tui.ui.panels import LinkPanel
from tests.test_ui_map import SIZE, settle, started

TOUR = ["--tour", "1.5,0.5", "2.5,0.6", "2.0,2.3"]


def read_bag(path: Path) -> dict[str, list[tuple[int, object]]]:
    """Every message of the bag by topic: (log time ns, the message deserialised)."""
    out: dict[str, list[tuple[int, object]]] = {}
    with AnyReader([path]) as reader:
        for connection, t, raw in reader.messages():
            out.setdefault(connection.topic, []).append((t, reader.deserialize(raw, connection.msgtype)))
        types = {c.topic: c.msgtype for c in reader.connections}
    assert types == {topic: TOPICS[topic] for topic in out}
    return out


@pytest.fixture(scope="module")
def recorded_run(tmp_path_factory) -> Path:
    """A mapping tour on the built-in simulator, recorded through the command line."""
    folder = tmp_path_factory.mktemp("bag") / "tour"
    saved = tmp_path_factory.mktemp("out") / "map.yaml"
    assert run(["run", *TOUR, "--record", str(folder), "--json", "--save-map", str(saved)]) == 0
    return folder


def test_a_recorded_run_holds_every_topic_with_its_type(recorded_run) -> None:
    messages = read_bag(recorded_run)
    assert set(messages) == set(TOPICS)
    for topic, entries in messages.items():
        times = [t for t, _ in entries]
        assert times == sorted(times), f"{topic} out of time order"
    # The estimate at the feedback rate; the truth beside it on the simulator.
    assert len(messages["/odom"]) == len(messages["/tf"]) == len(messages["/ground_truth"])
    base_in = [m for _, m in messages["/rmr/datagrams"] if m.stream == "base" and m.direction == "in"]
    assert len(messages["/odom"]) == len(base_in)  # every feedback after the first
    assert 45 <= len(base_in) / ((messages["/odom"][-1][0] - messages["/odom"][0][0]) / 1e9) <= 55  # 50 Hz
    last_odom = messages["/odom"][-1][1].pose.pose.position
    truth = messages["/ground_truth"][-1][1].pose.pose.position
    assert math.hypot(last_odom.x - 2.0, last_odom.y - 2.3) < 0.1 and math.hypot(truth.x - 2.0, truth.y - 2.3) < 0.1
    goals = [(m.pose.position.x, m.pose.position.y) for _, m in messages["/goal_pose"]]
    assert goals == [(1.5, 0.5), (2.5, 0.6), (2.0, 2.3)]
    assert messages["/plan"] and all(len(m.poses) >= 2 for _, m in messages["/plan"] if m.poses)
    events = [json.loads(m.data)["text"] for _, m in messages["/rmr/events"]]
    assert any("reached" in text for text in events)
    grid_times = [t for t, _ in messages["/map"]]
    assert all(b - a >= 0.99e9 for a, b in zip(grid_times, grid_times[1:]))  # at most 1 Hz


def test_the_datagrams_are_the_bytes_that_crossed_the_wire(recorded_run) -> None:
    messages = read_bag(recorded_run)
    datagrams = [m for _, m in messages["/rmr/datagrams"]]
    kinds = {(m.stream, m.direction) for m in datagrams}
    assert kinds == {("base", "in"), ("base", "out"), ("lidar", "in"), ("lidar", "out")}
    first_out = next(m for m in datagrams if m.stream == "base" and m.direction == "out")
    assert bytes(first_out.data)[:2] == bytes([0xAA, 0x55])  # the commands' header: the greeting's stop
    for m in datagrams:
        if m.direction == "in":
            (decode_feedback if m.stream == "base" else decode_scan)(bytes(m.data))  # decode, or raise
    scans_in = [m for m in datagrams if m.stream == "lidar" and m.direction == "in"]
    assert len(scans_in) == len(messages["/scan"])


def test_the_scan_follows_ros_conventions(recorded_run) -> None:
    messages = read_bag(recorded_run)
    datagrams = [m for _, m in messages["/rmr/datagrams"] if m.stream == "lidar" and m.direction == "in"]
    for (_, msg), raw in zip(messages["/scan"][::7], datagrams[::7]):
        scan = decode_scan(bytes(raw.data))
        assert msg.header.frame_id == "laser"
        assert msg.angle_min == pytest.approx(-math.pi) and msg.angle_increment > 0  # counter-clockwise
        assert len(msg.ranges) == len(scan)
        ranges = np.asarray(msg.ranges)
        assert np.isinf(ranges[~np.isfinite(ranges) | (ranges > msg.range_max)]).all()
        # Each valid record is in the bin of its angle, in metres.
        lidar = BrainConfig().lidar
        keep = lidar.hits(scan.angles, scan.ranges, scan.valid)
        bins = np.rint((scan.angles[keep] + math.pi) / msg.angle_increment).astype(int) % len(scan)
        assert np.all(ranges[bins] <= scan.ranges[keep] + 1e-6)
        assert np.isfinite(ranges).sum() >= 0.9 * keep.sum()


def test_a_bag_cut_off_by_a_killed_process_still_opens(tmp_path) -> None:
    """The directory as a killed process leaves it (no ``stop``): the files finished so far are
    named in the metadata and open; the one being written is not named."""
    system = started()
    recorder = Recorder(tmp_path / "cut", system.session, system.link, system.clock, BrainConfig().lidar)
    assert system.session.start_tour([(1.5, 0.5), (2.5, 0.6), (2.0, 2.3), (0.7, 3.0)])
    system.step_virtual(2.5 * bag_module.SPLIT_EVERY_S)
    files = sorted((tmp_path / "cut").glob("*.mcap"))
    assert len(files) == 3  # two finished, the third being written
    with AnyReader([tmp_path / "cut"]) as reader:
        assert [p.name for p in reader.paths] == ["cut"] and reader.message_count > 0
        seconds = reader.duration / 1e9
        odom = sum(c.msgcount for c in reader.connections if c.topic == "/odom")
    assert 1.8 * bag_module.SPLIT_EVERY_S <= seconds <= 2.0 * bag_module.SPLIT_EVERY_S
    assert odom == pytest.approx(50 * seconds, rel=0.05)
    recorder.stop()  # and once stopped, the third file joins
    with AnyReader([tmp_path / "cut"]) as reader:
        assert reader.duration / 1e9 > 2.2 * bag_module.SPLIT_EVERY_S


def test_a_full_disk_ends_the_recording_and_the_run_goes_on(tmp_path, monkeypatch, capsys) -> None:
    calls = {"n": 0}
    real = bag_module.Writer.write_message

    def full(self, *args, **kwargs):
        calls["n"] += 1
        if calls["n"] > 500:
            raise OSError(28, "No space left on device")
        return real(self, *args, **kwargs)

    monkeypatch.setattr(bag_module.Writer, "write_message", full)
    code = run(["run", "--goal", "1.5,0.5", "--record", str(tmp_path / "full"), "--json"])
    report = json.loads(capsys.readouterr().out)
    assert code == 0 and report["reached"]
    assert "No space left on device" in report["recording_failed"]


def test_recording_into_a_directory_that_exists_is_refused_before_the_robot_moves(tmp_path, capsys) -> None:
    (tmp_path / "old").mkdir()
    assert run(["run", "--goal", "1.5,0.5", "--record", str(tmp_path / "old")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "already exists" in err[0]


def test_ctrl_r_records_in_the_console_and_says_where(tmp_path, monkeypatch) -> None:
    from rmr_tui.cli.console import recording_control

    monkeypatch.chdir(tmp_path)

    async def scenario() -> None:
        system = started()
        control = recording_control(system, BrainConfig().lidar)
        control.folder = tmp_path
        app = RmrApp(system.session, recording=control)
        async with app.run_test(size=SIZE) as pilot:
            await settle(pilot, system, 0.1)
            before = str(app.query_one(LinkPanel).border_title)
            assert "built-in simulator" in before  # the robot's label, which the REC title keeps
            await pilot.press("ctrl+r")
            await settle(pilot, system, 1.0)
            assert control.recording
            assert str(app.query_one(LinkPanel).border_title).startswith(f"{before} · REC rmr-tui-")
            await pilot.press("ctrl+r")
            await settle(pilot, system, 0.2)
            assert not control.recording
            assert "recorded" in system.session.snapshot().log[-1].text
            assert str(app.query_one(LinkPanel).border_title) == before

    asyncio.run(scenario())
    bags = list(tmp_path.glob("rmr-tui-*"))
    assert len(bags) == 1
    messages = read_bag(bags[0])
    assert len(messages["/odom"]) >= 45  # about a second at 50 Hz


def test_the_recorder_refuses_a_directory_that_exists(tmp_path) -> None:
    system = started()
    (tmp_path / "taken").mkdir()
    with pytest.raises(OSError, match="already exists"):
        Recorder(tmp_path / "taken", system.session, system.link, system.clock, BrainConfig().lidar)


def test_the_message_definitions_are_ros_2s_own() -> None:
    """Each standard definition written into the schemas is the one ROS 2 Humble's type store
    (rosbags') generates; ours parses as a message definition with the fields replay reads."""
    from rosbags.typesys import Stores, get_typestore
    from rosbags.typesys.msg import get_types_from_msg

    from rmr_tui.record.msgdefs import DATAGRAM, MSGDEFS

    store = get_typestore(Stores.ROS2_HUMBLE)
    for msgtype, text in MSGDEFS.items():
        if msgtype != DATAGRAM:
            assert text == store.generate_msgdef(msgtype, ros_version=2)[0], msgtype
    own = MSGDEFS[DATAGRAM].split("=" * 80)[0]
    fields = get_types_from_msg(own, DATAGRAM)[DATAGRAM][1]
    assert [name for name, _ in fields] == ["stamp", "stream", "direction", "data", "session_s"]


def test_trials_record_one_bag_per_trial(tmp_path, capsys) -> None:
    folder = tmp_path / "trials"
    assert run(["trials", "--random", "2", "--seeds", "2", "--noise", "none", "--workers", "1",
                "--record", str(folder), "--json"]) == 0
    runs = json.loads(capsys.readouterr().out)["runs"]
    bags = sorted(p.name for p in folder.iterdir())
    assert bags == ["pair-000-seed-0", "pair-000-seed-1", "pair-001-seed-0", "pair-001-seed-1"]
    assert sorted(Path(r["recorded"]).name for r in runs) == bags
    for name in bags:
        assert len(read_bag(folder / name)["/odom"]) > 10
    assert run(["trials", "--random", "1", "--seeds", "1", "--record", str(folder)]) == 2  # it exists now


@settings(max_examples=40, deadline=None)
@given(rows=st.integers(1, 40), cols=st.integers(1, 40), frame=st.text("abcxyz_/", min_size=0, max_size=9),
       seed=st.integers(0, 1000))
def test_the_map_encoder_writes_the_bytes_ros_would(rows, cols, frame, seed) -> None:
    """record.cdr's OccupancyGrid (one copy of the cells) against mcap-ros2-support's general
    encoder, and read back by rosbags' CDR reader."""
    from mcap_ros2._dynamic import serialize_dynamic
    from rosbags.typesys import Stores, get_typestore

    from rmr_tui.record.cdr import encode_occupancy_grid
    from rmr_tui.record.msgdefs import MSGDEFS

    rng = np.random.default_rng(seed)
    cells = rng.integers(-1, 101, size=rows * cols).astype(np.int8)
    stamp = {"sec": int(rng.integers(0, 2**31)), "nanosec": int(rng.integers(0, 10**9))}
    pose = {"position": {"x": float(rng.normal()), "y": float(rng.normal()), "z": 0.0},
            "orientation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}}
    message = {"header": {"stamp": stamp, "frame_id": frame},
               "info": {"map_load_time": stamp, "resolution": 0.05, "width": cols, "height": rows, "origin": pose}}
    general = serialize_dynamic("nav_msgs/msg/OccupancyGrid", MSGDEFS["nav_msgs/msg/OccupancyGrid"])
    ours = encode_occupancy_grid({**message, "data": cells})
    assert ours == general["nav_msgs/msg/OccupancyGrid"]({**message, "data": cells.tolist()})
    back = get_typestore(Stores.ROS2_HUMBLE).deserialize_cdr(ours, "nav_msgs/msg/OccupancyGrid")
    assert back.header.frame_id == frame and (back.info.width, back.info.height) == (cols, rows)
    assert np.array_equal(back.data, cells)


def test_events_keep_coming_once_the_log_is_full_and_a_bad_datagram_derives_nothing(tmp_path) -> None:
    system = started()
    for i in range(600):  # more than the log keeps
        system.session.note(f"old {i}")
    recorder = Recorder(tmp_path / "full", system.session, system.link, system.clock, BrainConfig().lidar)
    system.step_virtual(0.2)
    for i in range(3):
        system.session.note(f"new {i}")
        system.step_virtual(0.1)
    system.link.lidar_datagram(b"\x00\x01")  # garbage on the lidar port
    recorder.stop()
    messages = read_bag(tmp_path / "full")
    texts = [json.loads(m.data)["text"] for _, m in messages["/rmr/events"]]
    assert texts == ["new 0", "new 1", "new 2"]  # the old log is not this bag's
    lidar_in = [m for _, m in messages["/rmr/datagrams"] if m.stream == "lidar" and m.direction == "in"]
    assert bytes(lidar_in[-1].data) == b"\x00\x01"  # recorded as it came ...
    assert len(messages["/scan"]) == len(lidar_in) - 1  # ... but no scan made of it
