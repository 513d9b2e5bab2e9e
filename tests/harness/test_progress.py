"""Progress lines on a stderr that is not a terminal (SLURM, nohup, CI): every
`progress_every` seconds, none with 0."""

import fcntl
import io
import os
import pty
import struct
import subprocess
import termios
import time

import pytest

from shepherd.harness.progress import ProgressLines, duration
from tests.helpers import shepherd_run, shepherd_start

RUN = ("experiment=single", "seeds=2", "steps=600", "workers=1", "report=false")


def test_a_line_counts_runs_run_steps_rate_and_eta():
    sink = io.StringIO()
    lines = ProgressLines(total=4000, runs=4, every=3600, file=sink)
    try:
        lines.update(1000)
        lines.set_postfix_str("runs done 1/4")
        lines.start = time.monotonic() - 10  # 1,000 run-steps in 10 s
        text = lines.line()
    finally:
        lines.close()
    assert text.startswith("progress: runs done 1/4, run-steps 1,000/4,000 (25%), 100 run-steps/s")
    assert text.endswith("ETA 30s")
    assert sink.getvalue() == ""  # nothing before the first interval


def test_lines_come_from_the_timer_while_nothing_reports():
    sink = io.StringIO()
    lines = ProgressLines(total=10, runs=1, every=0.02, file=sink)
    time.sleep(0.2)
    lines.close()
    printed = sink.getvalue().splitlines()
    assert len(printed) >= 3
    assert all(p.startswith("progress: runs done 0/1, run-steps 0/10 (0%)") for p in printed)
    assert printed[0].endswith("ETA ?")


@pytest.mark.parametrize("seconds,text", [(5, "5s"), (65, "1m05s"), (7260, "2h01m")])
def test_duration(seconds, text):
    assert duration(seconds) == text


@pytest.mark.parametrize("every,lines", [(0.05, True), (0, False)])
@pytest.mark.slow
def test_a_sweep_off_a_terminal_prints_progress_lines_unless_0(tmp_path, every, lines):
    result = shepherd_run(*RUN, f"progress_every={every}", f"out={tmp_path / 'o'}", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    printed = [line for line in result.stderr.splitlines() if line.startswith("progress: ")]
    assert bool(printed) == lines, result.stderr
    if lines:
        assert any("run-steps/s, ETA" in line for line in printed)
        assert any("/1,200" in line for line in printed)


@pytest.mark.slow
def test_a_sweep_on_a_terminal_keeps_the_bar(tmp_path):
    main, terminal = pty.openpty()
    # a new terminal is 0 columns wide, and tqdm draws nothing in 0 columns
    fcntl.ioctl(terminal, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 100, 0, 0))
    args = [*RUN, "progress_every=0.05", f"out={tmp_path / 'o'}"]
    with shepherd_start(
        *args, cwd=tmp_path, stdout=subprocess.DEVNULL, stderr=terminal, text=False
    ) as process:
        os.close(terminal)
        seen = b""
        while True:
            try:
                chunk = os.read(main, 4096)
            except OSError:  # the terminal's other end closed with the process
                break
            if not chunk:
                break
            seen += chunk
    os.close(main)
    assert process.returncode == 0, seen
    assert b"run-steps" in seen and b"progress: " not in seen
