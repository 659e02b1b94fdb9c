"""The console repaints only what changed: the map's and the lidar's rows whose strips differ,
a border title only when its text does, nothing when a snapshot brings nothing new; the map's
overlays land on the same bits as a dot canvas would give; and the first frame waits for
neither numba nor scipy (the planner's kernels load after it, before the link opens)."""

from __future__ import annotations

import asyncio
import subprocess
import sys
from dataclasses import replace

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from textual.geometry import Region

from rmr_tui.render.braille import BrailleCanvas, point_bits
from rmr_tui.render.map_frame import MapFrame, MapTransform
from rmr_tui.ui.app import WIDE_COLUMNS, RmrApp
from rmr_tui.ui.lidar_view import LidarView
from rmr_tui.ui.map_view import MapView
from rmr_tui.ui.panels import PosePanel
from rmr_tui.ui.repaint import set_border
from rmr_tui.ui.scene import map_scene
from tests.test_ui_map import SIZE, settle, started

WIDE = (150, 40)  # the map and the lidar both shown (from WIDE_COLUMNS)


@settings(max_examples=150, deadline=None)
@given(width=st.integers(1, 30), height=st.integers(1, 12), seed=st.integers(0, 10_000))
def test_point_bits_are_the_bits_a_dot_canvas_gives(width, height, seed) -> None:
    rng = np.random.default_rng(seed)
    n = int(rng.integers(0, 300))
    px = rng.uniform(-5.0, width * 2 + 5.0, n)
    py = rng.uniform(-5.0, height * 4 + 5.0, n)
    px[rng.random(n) < 0.05] = np.nan
    canvas = BrailleCanvas(width, height)
    canvas.plot(px, py)
    assert np.array_equal(point_bits(px, py, width, height), canvas.cell_bits())


def _scene_with_hits(hits: np.ndarray):
    system = started()
    return replace(map_scene(system.session.snapshot()), hits=hits)


def test_an_unchanged_row_is_handed_back_as_the_same_line() -> None:
    scene = _scene_with_hits(np.array([[1.0, 1.0], [2.0, 2.0]]))
    frame = MapFrame(MapTransform(1.5, 1.5, 0.05, 40, 20))
    first = frame.render(scene)
    moved = frame.render(replace(scene, hits=np.array([[1.0, 1.0], [2.0, 2.3]])))
    changed = [i for i, (a, b) in enumerate(zip(first, moved)) if a is not b]
    assert 1 <= len(changed) <= 2  # the row the hit left and the row it came to (one, if the same)
    assert all(a == b for i, (a, b) in enumerate(zip(first, moved)) if i not in changed)
    assert all(first[i] != moved[i] for i in changed)


def _recording(widget) -> list[tuple[Region, ...]]:
    calls: list[tuple[Region, ...]] = []
    original = widget.refresh

    def refresh(*regions, **options):
        calls.append(regions)
        return original(*regions, **options)

    widget.refresh = refresh
    return calls


def test_the_map_repaints_only_the_rows_a_moved_hit_changes() -> None:
    async def run() -> None:
        system = started()
        app = RmrApp(system.session)
        async with app.run_test(size=SIZE) as pilot:
            await settle(pilot, system, 0.5)
            view = app.query_one(MapView)
            scene = replace(view.scene, hits=np.array([[1.0, 1.5]]))
            view.show(scene)  # no await from here on: the frame timer shows nothing in between
            calls = _recording(view)
            assert not view.show(scene)  # nothing new: no repaint at all
            assert view.show(replace(scene, hits=np.array([[1.0, 1.6]])))
            assert len(calls) == 1 and calls[0], "the rows, not the whole widget"
            rows = {region.y + k for region in calls[0] for k in range(region.height)}
            was, now = (view.transform.to_cell(1.0, y) for y in (1.5, 1.6))
            assert was is not None and now is not None
            assert now[1] in rows and rows <= {was[1], now[1]} and len(rows) < view.size.height
            assert all(region.width == view.size.width for region in calls[0])

    asyncio.run(run())


def test_a_standing_robot_repaints_neither_view_nor_the_pose_panel() -> None:
    assert WIDE[0] >= WIDE_COLUMNS

    async def run() -> None:
        system = started()
        app = RmrApp(system.session)
        async with app.run_test(size=WIDE) as pilot:
            await settle(pilot, system, 1.0)
            await settle(pilot, system, 0.5)
            views = [app.query_one(MapView), app.query_one(LidarView), app.query_one(PosePanel)]
            calls = [_recording(view) for view in views]
            for _ in range(3):  # scans keep coming, to a noiseless simulator's standing robot
                await settle(pilot, system, 0.2)
            whole = [sum(1 for regions in c if not regions) for c in calls]
            assert whole == [0, 0, 0], f"whole-widget repaints of map, lidar, pose: {whole}"
            rows = [sum(region.height for regions in c for region in regions) for c in calls]
            assert rows == [0, 0, 0], f"rows repainted in map, lidar, pose: {rows}"

    asyncio.run(run())


def test_a_border_title_set_again_to_the_same_text_repaints_nothing() -> None:
    async def run() -> None:
        system = started()
        app = RmrApp(system.session)
        async with app.run_test(size=SIZE) as pilot:
            panel = app.query_one(PosePanel)
            calls = _recording(panel)
            set_border(panel, "[b]Pose[/b] · x", "[ ] zoom")  # markup-like text comes back as markup
            set_border(panel, "[b]Pose[/b] · x", "[ ] zoom")
            set_border(panel, title="[b]Pose[/b] · x")
            assert len(calls) == 2  # the title once, the subtitle once
            set_border(panel, title="Pose · y")
            assert len(calls) == 3
            await pilot.pause()

    asyncio.run(run())


def test_the_first_frame_comes_before_the_kernels_and_the_link() -> None:
    order: list[str] = []

    async def run() -> None:
        system = started()

        async def link() -> None:
            order.append("link")
            await asyncio.Event().wait()

        app = RmrApp(system.session, runner=link, prepare=lambda: order.append("prepare"))
        app.call_after_refresh(lambda: order.append("frame"))
        async with app.run_test(size=SIZE) as pilot:
            await pilot.pause()
            await pilot.pause()

    asyncio.run(run())
    assert order[:3] == ["frame", "prepare", "link"]


def test_the_console_imports_neither_numba_nor_scipy_before_its_first_frame() -> None:
    probe = ("import sys; import rmr_tui.cli, rmr_tui.ui.app, rmr_tui.wiring, rmr_tui.headless.run; "
             "print(sorted({m.split('.')[0] for m in sys.modules} & {'numba', 'scipy', 'distributed'}))")
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"
