"""Replay of a recording through the brain (``rmr-tui replay DIR --headless``): a bag recorded
on the built-in simulator, with noise, rebuilds the very map the run saved, cell for cell, and
the same final pose; nothing is sent anywhere; what is not a recording is one line, exit 2."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from rmr_algos.mapio import load_map
from rmr_tui.cli import run

TOUR = ["--tour", "1.5,0.5", "2.5,0.6", "2.0,2.3", "0.7,3.0"]


@pytest.fixture(scope="module")
def noisy_run(tmp_path_factory) -> tuple[Path, dict]:
    folder = tmp_path_factory.mktemp("replay")
    report = folder / "run.json"
    argv = ["run", *TOUR, "--noise", "default", "--seed", "3", "--record", str(folder / "bag"),
            "--save-map", str(folder / "run.yaml"), "--json"]
    import contextlib
    import io
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        assert run(argv) == 0
    report.write_text(out.getvalue())
    return folder, json.loads(out.getvalue())


def test_replaying_a_simulator_recording_rebuilds_its_map_and_its_pose(noisy_run, capsys) -> None:
    folder, ran = noisy_run
    assert run(["replay", str(folder / "bag"), "--headless", "--save-map", str(folder / "replay.yaml"), "--json"]) == 0
    replayed = json.loads(capsys.readouterr().out)
    assert np.array_equal(load_map(folder / "replay.yaml").log_odds > 0, load_map(folder / "run.yaml").log_odds > 0)
    assert np.array_equal(load_map(folder / "replay.yaml").states(), load_map(folder / "run.yaml").states())
    assert (folder / "replay.pgm").read_bytes() == (folder / "run.pgm").read_bytes()
    for mine, theirs in zip(replayed["final_pose"][:2], ran["final_pose"][:2]):
        assert abs(mine - theirs) <= 0.001
    assert replayed["distance_m"] == pytest.approx(ran["path_length_m"], abs=0.05)
    assert replayed["feedback"] > 600 and replayed["scans"] > 120
    assert replayed["sent_nowhere"] > 0  # the replayed brain spoke; nothing carried it


def test_another_odometry_on_the_same_recording_gives_another_answer(noisy_run, capsys) -> None:
    """With the default noise the wheels slip and the gyro drifts differently: encoder
    odometry ends elsewhere, which is what a student replays a recording to see."""
    folder, ran = noisy_run
    assert run(["replay", str(folder / "bag"), "--headless", "--odometry", "encoder", "--json"]) == 0
    encoder = json.loads(capsys.readouterr().out)
    apart = ((encoder["final_pose"][0] - ran["final_pose"][0]) ** 2
             + (encoder["final_pose"][1] - ran["final_pose"][1]) ** 2) ** 0.5
    assert apart > 0.02  # centimetres apart, not a rounding: the datagrams were read another way
    assert encoder["feedback"] > 600


def test_the_console_replay_is_refused_in_one_line_until_it_exists(noisy_run, capsys) -> None:
    assert run(["replay", str(noisy_run[0] / "bag")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--headless" in err[0]


@pytest.mark.parametrize("make", ["missing", "empty", "garbage_metadata", "garbage_mcap"])
def test_what_is_not_a_recording_is_one_line_and_exit_2(tmp_path, capsys, make) -> None:
    bag = tmp_path / "bag"
    if make != "missing":
        bag.mkdir()
    if make == "garbage_metadata":
        (bag / "metadata.yaml").write_text("rosbag2_bagfile_information: [1, 2\n")
    if make == "garbage_mcap":
        (bag / "metadata.yaml").write_text("rosbag2_bagfile_information:\n  relative_file_paths: [bag_0.mcap]\n")
        (bag / "bag_0.mcap").write_bytes(b"\x89MCAP0\r\n" + bytes(100))
    assert run(["replay", str(bag), "--headless"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and str(bag) in err[0] and "Traceback" not in err[0]


def test_a_damaged_recording_is_one_line_and_exit_2(noisy_run, tmp_path, capsys) -> None:
    import random
    import shutil

    bag = tmp_path / "bag"
    shutil.copytree(noisy_run[0] / "bag", bag)
    first = sorted(bag.glob("*.mcap"))[0]
    data = bytearray(first.read_bytes())
    rng = random.Random(1)
    for _ in range(200):
        data[rng.randrange(len(data))] = rng.randrange(256)
    first.write_bytes(bytes(data))
    assert run(["replay", str(bag), "--headless"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and first.name in err[0]
