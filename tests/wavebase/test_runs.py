"""wavebase.runs: one run per output folder, for every long command (issue 14, item 2)."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

from wavebase.errors import ConfigError
from wavebase.runs import LOCK_NAME, folder_lock
from wavechain.cli import main

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture
def live_pid():
    proc = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
    yield proc.pid
    proc.kill()
    proc.wait()


def hold(folder: Path, pid: int, command: str = "wavechain other") -> None:
    folder.mkdir(parents=True, exist_ok=True)
    (folder / LOCK_NAME).write_text(f"{pid}\n{os.uname().nodename}\n{command}\n")


def test_lock_held_by_a_live_process_is_refused_and_a_dead_ones_taken_over(tmp_path, live_pid):
    hold(tmp_path, live_pid, "wavechain hindcast mine.toml")
    with pytest.raises(ConfigError, match=rf"pid {live_pid} .*wavechain hindcast mine.toml"):
        with folder_lock(tmp_path):
            pass
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    hold(tmp_path, dead.pid)
    with folder_lock(tmp_path) as path:
        assert path.read_text().split("\n")[0] == str(os.getpid())
    assert not (tmp_path / LOCK_NAME).exists()


@pytest.mark.parametrize("command", [
    ["hindcast", str(ROOT / "data" / "sicily_storm" / "case.toml")],
    ["run", str(ROOT / "data" / "chain.toml")],
])
def test_busy_folder_is_refused_by_hindcast_and_run(tmp_path, capsys, live_pid, command):
    out = tmp_path / "busy"
    hold(out, live_pid)
    assert main([*command, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "another run is writing into this folder" in err and f"pid {live_pid}" in err
    assert (out / LOCK_NAME).is_file()  # the other run's lock is left alone
