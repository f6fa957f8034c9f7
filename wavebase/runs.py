"""Run folders shared by every long command: one run at a time per folder, and Ctrl-C that
stops a run cleanly.

:func:`folder_lock` holds ``DIR/.wavechain.lock`` (the owner's pid, host and command) for the
life of a run, so that a second run into the same output folder is refused with the name of
the first instead of both writing into it. A lock left by a process that has gone (kill -9, a
power cut) is taken over, with a warning.

:class:`StopRequest` turns the first Ctrl-C (SIGINT) of a run into a request that the time
loop checks after each step: it writes its checkpoint or hot start and then raises
KeyboardInterrupt, so the interrupt loses nothing. A second Ctrl-C stops at once.
"""

from __future__ import annotations

import contextlib
import logging
import os
import signal
import socket
import sys
import threading
from pathlib import Path
from typing import Iterator

from wavebase.errors import ConfigError

LOCK_NAME = ".wavechain.lock"

log = logging.getLogger(__name__)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # someone else's process: alive
        return True
    return True


def _read_lock(path: Path) -> tuple[int, str, str]:
    """(pid, host, command) of a lock file; pid 0 when it cannot be read."""
    try:
        pid, host, command = (path.read_text().split("\n", 2) + ["", ""])[:3]
        return int(pid), host, command.strip()
    except (OSError, ValueError):
        return 0, "", ""


@contextlib.contextmanager
def folder_lock(folder, command: str | None = None) -> Iterator[Path]:
    """Hold the lock of the run folder ``folder`` (created if absent) while the block runs.

    Raises
    ------
    ConfigError
        If another live process holds it: naming its pid, host and command.
    """
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / LOCK_NAME
    command = command or " ".join(["wavechain", *sys.argv[1:]])
    me = f"{os.getpid()}\n{socket.gethostname()}\n{command}\n"
    for _ in range(2):
        try:
            fd = os.open(path, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
        except FileExistsError:
            pid, host, other = _read_lock(path)
            if pid == os.getpid() and host == socket.gethostname():
                raise ConfigError(f"{folder}: this process already runs into this folder") from None
            if pid and (host != socket.gethostname() or _alive(pid)):
                raise ConfigError(f"{folder}: another run is writing into this folder (pid {pid} on {host}: "
                                  f"{other or 'unknown command'}); wait for it to end or choose another --out "
                                  f"(remove {path} only if that process is gone)") from None
            log.warning("%s: taking over the lock of a run that has gone (pid %s on %s)", folder, pid, host or "?")
            path.unlink(missing_ok=True)
            continue
        with os.fdopen(fd, "w") as fh:
            fh.write(me)
        break
    else:
        raise ConfigError(f"{folder}: could not take the run lock {path}; remove it if no run is going on")
    try:
        yield path
    finally:
        if _read_lock(path)[0] == os.getpid():
            path.unlink(missing_ok=True)


class StopRequest:
    """Context manager: the first Ctrl-C sets ``requested`` (the loop checkpoints and stops),
    a second raises KeyboardInterrupt at once. Outside the main thread it does nothing."""

    def __init__(self):
        self.requested = False
        self._old = None

    def __enter__(self):
        if threading.current_thread() is threading.main_thread():
            self._old = signal.signal(signal.SIGINT, self._handler)
        return self

    def _handler(self, signum, frame):
        if self.requested:  # a second Ctrl-C: stop at once
            raise KeyboardInterrupt
        self.requested = True

    def __exit__(self, *exc):
        if self._old is not None:
            signal.signal(signal.SIGINT, self._old)
