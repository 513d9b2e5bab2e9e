"""shepherd-watch: frames show the board, each Shepherd's Q-field and grid; recordings decode."""

import sys

import numpy as np
import pytest
from helpers import in_process, shepherd

from shepherd.agents.multi import MultiShepherd
from shepherd.agents.shepherd import Shepherd
from shepherd.env import Rules, WaterWorldVectorEnv
from shepherd.env.waterworld.render import BACKGROUND, BAD_COLOR, GOOD_COLOR, PLAYER_COLOR
from shepherd.harness.runner import run_batch
from shepherd.viz.video import GifRecorder, VideoError, Window, check_writable, open_recorder
from shepherd.viz.watch import (
    GRID_COLOR,
    HEAT_LEVELS,
    HEAT_LUT,
    PALETTE,
    STATE_COLOR,
    FieldView,
    watch_run,
)

RULES = Rules(num_creeps=2)  # 48 x 48, r = 2, the player's box [0, 44]^2
BOX = 44.0


def obs_of(player, creeps):
    """(1, obs) from a player (x, y) and creeps [(is_good, x, y), ...]."""
    return np.array([[player[0], player[1], 0.0, 0.0] + [v for c in creeps for v in c]], float)


def level_of(color) -> int:
    """The heat level of a colour of HEAT_LUT."""
    hits = np.flatnonzero((HEAT_LUT == np.asarray(color)).all(axis=1))
    assert len(hits) == 1, f"{color} is not a heat colour"
    return int(hits[0])


def cell_centre_pixel(bx, by, n, scale):
    """(row, col) of the pixel at the centre of cell (bx, by) of an n x n grid on [0, 44]^2."""
    return int((by + 0.5) * BOX / n * scale), int((bx + 0.5) * BOX / n * scale)


def test_frame_is_the_board_then_one_panel_per_shepherd():
    view = FieldView(Shepherd(3, RULES, rng=0), RULES, scale=4)
    frame = view.frame(obs_of((10, 10), [(1, 30, 30), (0, 40, 8)]))
    assert frame.dtype == np.uint8 and frame.shape == (192, 192 + view.gap + 192, 3)
    multi = FieldView(MultiShepherd.of([3, 7, 23], RULES, rng=0), RULES, scale=2)
    assert multi.frame(obs_of((10, 10), [(1, 30, 30), (0, 40, 8)])).shape == (96, 5 * 96 + 4 * 2, 3)
    lexi = FieldView(MultiShepherd.of([3, 7], RULES, rng=0, mode="lexicographic"), RULES, 2)
    assert lexi.frame(obs_of((10, 10), [(1, 30, 30), (0, 40, 8)])).shape[1] == 3 * 96 + 2 * 2


def test_the_board_shows_player_and_creeps_in_ple_colours():
    scale = 3
    view = FieldView(Shepherd(3, RULES, rng=0), RULES, scale=scale)
    frame = view.frame(obs_of((10, 20), [(1, 30, 30), (0, 40, 8)]))
    board = frame[:, view.panel_columns(0)]
    r = RULES.radius
    # PLE draws the player with its top-left at its position, creeps centred on theirs
    assert tuple(board[(20 + r) * scale + 1, (10 + r) * scale + 1]) == PLAYER_COLOR
    assert tuple(board[30 * scale + 1, 30 * scale + 1]) == GOOD_COLOR
    assert tuple(board[8 * scale + 1, 40 * scale + 1]) == BAD_COLOR
    assert tuple(board[2, 2]) == BACKGROUND
    # in the panel the player is centred on its position (the game's coordinates)
    panel = frame[:, view.panel_columns(1)]
    assert tuple(panel[20 * scale + 1, 10 * scale + 1]) == PLAYER_COLOR
    assert tuple(panel[30 * scale + 1, 30 * scale + 1]) == GOOD_COLOR


def test_the_brightest_cell_is_the_field_max_of_a_hand_set_q():
    n, scale = 3, 6
    sh = Shepherd(n, RULES, rng=0, dtype="float64")
    # a green creep in cell (2, 2) = 8 and a red one in cell (0, 0) = 0; the player in (0, 2)
    obs = obs_of((5, 40), [(1, 40, 40), (0, 3, 3)])
    sh.q[0, 4, 2, 8] = 1.0  # player in the centre cell, action right: the green Id says 1
    sh.q[0, 6, :, 0] = 0.5  # player in cell (2, 0): the red Id says 0.5 for every action
    sh.q[0, 5, 3, 8] = 0.25
    view = FieldView(sh, RULES, scale=scale)
    panel = view.frame(obs)[:, view.panel_columns(1)]
    levels = np.array(
        [
            [level_of(panel[cell_centre_pixel(bx, by, n, scale)]) for by in range(n)]
            for bx in range(n)
        ]
    ).ravel()  # in cell order, bx * N + by
    top, mid = HEAT_LEVELS - 1, round(0.5 * (HEAT_LEVELS - 1))
    assert levels.argmax() == 4 and levels[4] == top
    assert levels[6] == round(0.25 * (HEAT_LEVELS - 1))  # field max -0.5 of a scale of 1
    assert levels[5] == round(0.625 * (HEAT_LEVELS - 1))  # 0.25
    assert np.all(levels[[0, 1, 2, 3, 7, 8]] == mid)  # a zero field is the middle colour
    # the player's cell (0, 2), rows 176..287, is outlined all round, and only it
    for row, col in [(176, 60), (287, 60), (230, 0), (230, 87)]:
        assert tuple(panel[row, col]) == STATE_COLOR
    assert tuple(panel[175, 60]) != STATE_COLOR and tuple(panel[230, 88]) != STATE_COLOR


def test_grid_lines_are_at_the_cell_boundaries():
    n, scale = 7, 5
    view = FieldView(Shepherd(n, RULES, rng=0), RULES, scale=scale)
    frame = view.frame(obs_of((2, 2), [(1, 3, 3), (0, 6, 6)]))  # sprites in the top-left
    panel = frame[:, view.panel_columns(1)]
    row = int(3.5 * BOX / n * scale)  # the middle of cell row 3: no sprite, no line
    lines = np.flatnonzero((panel[row] == GRID_COLOR).all(axis=1))
    # the first pixel whose centre (c + 0.5) / scale reaches k * 44 / n, for k = 1..n
    want = [int(np.ceil(k * BOX / n * scale - 0.5)) for k in range(1, n + 1)]
    np.testing.assert_array_equal(lines, want)


def test_the_combined_panel_is_the_prioritized_sum():
    multi = MultiShepherd.of([2, 4], RULES, rng=0, priorities=[1.0, 3.0], dtype="float64")
    rng = np.random.default_rng(0)
    for sh in multi.shepherds:
        sh.q[:] = rng.normal(size=sh.q.shape)
    obs = obs_of((42, 42), [(1, 20, 20), (0, 30, 10)])
    view = FieldView(multi, RULES, scale=4)
    panel = view.frame(obs)[:, view.panel_columns(3)]
    f2, f4 = (sh.field_map(obs) for sh in multi.shepherds)  # (4, A), (16, A)
    # N4 refines N2, so the sum is constant on each N4 cell; its centres are off the sprites
    centres = multi.shepherds[1].grid.centres()
    c2 = multi.shepherds[0].grid.cells(centres)
    values = (1.0 * f2[c2] + 3.0 * f4).max(axis=1)  # (16,)
    want = np.rint((values / np.abs(values).max() + 1) / 2 * (HEAT_LEVELS - 1))
    got = [level_of(panel[int(y * 4), int(x * 4)]) for x, y in centres]
    np.testing.assert_array_equal(got, want)
    assert len(set(got)) > 8  # the test sees many levels, not a flat panel


def test_watching_does_not_change_the_run():
    rules = Rules(num_creeps=8)
    seen = []
    agent = Shepherd(5, rules, rng=[np.random.default_rng(3)])
    view = FieldView(agent, rules, scale=1)
    totals = watch_run(
        agent,
        WaterWorldVectorEnv(1, num_creeps=8, continuous=True),
        3,
        300,
        7,
        lambda obs, t, tot: seen.append(view.frame(obs)) or True,
    )
    plain = Shepherd(5, rules, rng=[np.random.default_rng(3)])
    trace = run_batch(plain, WaterWorldVectorEnv(1, num_creeps=8, continuous=True), [3], 300)
    np.testing.assert_array_equal(agent.q, plain.q)
    assert totals["reward"] == trace.reward.sum() and totals["frames"] == len(seen) == 43
    assert totals["green"] == trace.green.sum() and totals["steps"] == 300


def test_a_gif_holds_the_frames_exactly(tmp_path):
    from PIL import Image

    view = FieldView(MultiShepherd.of([3, 7], RULES, rng=0), RULES, scale=2)
    frames = [view.frame(obs_of((x, 10), [(1, 30, 30), (0, 40, 8)])) for x in (5, 20, 35)]
    recorder = open_recorder(tmp_path / "out.gif", 20, PALETTE)
    assert isinstance(recorder, GifRecorder)
    for frame in frames:
        assert recorder.write(frame)
    recorder.close()
    with Image.open(tmp_path / "out.gif") as gif:
        assert gif.n_frames == 3 and gif.size == (frames[0].shape[1], frames[0].shape[0])
        for i, frame in enumerate(frames):
            gif.seek(i)
            np.testing.assert_array_equal(np.asarray(gif.convert("RGB")), frame)


def test_bad_recordings_are_clear_errors(tmp_path, monkeypatch):
    with pytest.raises(VideoError, match=r"must end in \.gif or \.mp4"):
        open_recorder(tmp_path / "out.avi", 30, PALETTE)
    with pytest.raises(VideoError, match="does not exist"):
        open_recorder(tmp_path / "no" / "out.gif", 30, PALETTE)
    monkeypatch.setitem(sys.modules, "imageio", None)  # the video extra not installed
    with pytest.raises(VideoError, match=r"pip install -e '\.\[video\]'"):
        open_recorder(tmp_path / "out.mp4", 30, PALETTE)


def test_the_write_check_leaves_no_file_and_an_old_one_as_it_was(tmp_path):
    old = tmp_path / "old.gif"
    old.write_bytes(b"keep me")
    check_writable(old)
    check_writable(tmp_path / "new.gif")
    assert old.read_bytes() == b"keep me" and sorted(tmp_path.iterdir()) == [old]
    (tmp_path / "dir.gif").mkdir()
    with pytest.raises(VideoError, match="it is a folder"):
        open_recorder(tmp_path / "dir.gif", 30, PALETTE)


def test_an_mp4_has_the_frames(tmp_path):
    imageio = pytest.importorskip("imageio.v2")
    pytest.importorskip("imageio_ffmpeg")
    view = FieldView(Shepherd(3, RULES, rng=0), RULES, scale=3)
    recorder = open_recorder(tmp_path / "out.mp4", 10, PALETTE)
    for x in (5, 15, 25, 35):
        recorder.write(view.frame(obs_of((x, 10), [(1, 30, 30), (0, 40, 8)])))
    recorder.close()
    frames = imageio.mimread(tmp_path / "out.mp4")
    assert len(frames) == 4 and frames[0].shape == (144, 2 * 144 + 3 + 1, 3)  # padded to even


def test_the_window_stops_when_closed():
    import pygame

    window = Window(fps=1000)
    agent = Shepherd(3, RULES, rng=0)
    view = FieldView(agent, RULES, scale=2)

    def show(obs, t, totals):
        shown = window.write(view.frame(obs), f"step {t}")
        pygame.event.post(pygame.event.Event(pygame.QUIT))  # the user closes it
        return shown

    totals = watch_run(
        agent, WaterWorldVectorEnv(1, num_creeps=2, continuous=True), 0, 100, 10, show
    )
    window.close()
    assert totals["frames"] == 1 and totals["steps"] == 10


def test_not_a_shepherd_or_a_bad_scale():
    from shepherd.agents.baselines import RandomAgent

    with pytest.raises(ValueError, match="only Shepherds"):
        FieldView(RandomAgent(1, 0), RULES)
    with pytest.raises(ValueError, match="scale must be a positive integer"):
        FieldView(Shepherd(3, RULES), RULES, scale=0)


def _watch(*args, cwd):
    return in_process("watch", *args, cwd=cwd)


@pytest.mark.slow
def test_cli_records_a_gif(tmp_path):
    from PIL import Image

    out = tmp_path / "run.gif"
    # the command's exit 0, in a shell (its refusals are tested in this process)
    done = shepherd(
        "watch",
        "--resolutions",
        "3",
        "7",
        "--steps",
        "30",
        "--every",
        "10",
        "--scale",
        "2",
        "--record",
        str(out),
        "--set",
        "mode=weighted",
        cwd=tmp_path,
    )
    assert done.returncode == 0, done.stderr
    assert "30 steps, 3 frames" in done.stdout
    with Image.open(out) as gif:  # board, N3, N7, combined: 4 panels of 96 and 3 gaps of 2
        assert gif.n_frames == 3 and gif.size == (4 * 96 + 3 * 2, 96)
    # lexicographic (the default) has no one combined field: board, N3, N7
    done = _watch(
        "--resolutions",
        "3",
        "7",
        "--steps",
        "10",
        "--every",
        "10",
        "--scale",
        "2",
        "--record",
        str(out),
        cwd=tmp_path,
    )
    assert done.returncode == 0, done.stderr
    with Image.open(out) as gif:
        assert gif.size == (3 * 96 + 2 * 2, 96)


@pytest.mark.parametrize(
    "record, message",
    [
        ("missing/out.gif", "folder 'missing' does not exist"),
        ("/etc/hostname/out.gif", "'/etc/hostname' is a file, not a folder"),
        # read-only for root too (permission bits do not stop root)
        ("/proc/shepherd-cannot-write.gif", "cannot record to '/proc/shepherd-cannot-write.gif'"),
        ("/proc/shepherd-cannot-write.mp4", "cannot record to '/proc/shepherd-cannot-write.mp4'"),
        ("folder.gif", "'folder.gif': it is a folder"),
        ("out.avi", "must end in .gif or .mp4"),
    ],
)
def test_cli_refuses_an_unwritable_recording_before_any_step(tmp_path, record, message):
    (tmp_path / "folder.gif").mkdir()
    done = _watch(
        "--resolutions",
        "3",
        "--steps",
        "30",
        "--every",
        "10",
        "--scale",
        "1",
        "--record",
        record,
        cwd=tmp_path,
    )
    assert done.returncode == 2, done.stderr
    assert message in done.stderr and "Traceback" not in done.stderr
    assert "a frame every" not in done.stdout  # printed just before the first step
    assert sorted(p.name for p in tmp_path.iterdir()) == ["folder.gif"]


@pytest.mark.parametrize(
    "args, message",
    [
        (["--agent", "greedy"], "only Shepherds have Q-fields"),
        (["--agent", "nope"], "--agent must be one of"),
        (["--set", "gamma=7"], "agent.gamma"),
        (["--set", "nokey=1"], "nokey"),
        (["--every", "0"], "--every: must be a positive number"),
        (["--seed", str(2**32)], "--seed: must be an integer from 0 to 4294967295"),
        (
            ["--set", "tolerance=-1"],
            "agent.tolerance (composition multi_3_7_23) must be a finite number >= 0",
        ),
        (["--set", "q_init=nan"], "agent.q_init (composition multi_3_7_23) must be a finite"),
    ],
)
def test_cli_bad_input_is_a_message_not_a_traceback(tmp_path, args, message):
    done = _watch(*args, "--steps", "5", cwd=tmp_path)
    assert done.returncode == 2
    assert message in done.stderr and "Traceback" not in done.stderr
    assert not list(tmp_path.iterdir())


def test_watch_drops_per_resolution_keys_made_for_other_resolutions():
    from shepherd.cli.watch import agent_spec

    spec = agent_spec("multi_3_7_23", [3, 7], [])
    assert spec["kind"] == "multi" and spec["priorities"] is None and spec["red_weights"] is None
    spec = agent_spec("multi_3_7_23", [3, 7], ["red_weights=[0,-1]"])
    assert spec["red_weights"] == [0, -1]
    assert agent_spec("multi_3_7_23", [3, 7, 23], [])["red_weights"] == [0, 0, -1]
    assert agent_spec("multi_3_7_23", [7], [])["kind"] == "shepherd"
