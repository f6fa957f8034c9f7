"""Writing output files so that nothing already written is lost or half-written.

Every writer in the project goes through :func:`atomic_path`: the data go to a temporary
file beside the target, which replaces the target only once it is complete. A crash or an
error mid-write leaves the previous file untouched.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from pathlib import Path
from typing import Iterator


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike) -> Iterator[Path]:
    """Yield a temporary path in the target's folder; on success it replaces ``path``.

    Examples
    --------
    >>> with atomic_path("out.nc") as tmp:          # doctest: +SKIP
    ...     dataset.to_netcdf(tmp)
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp_name = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    os.close(fd)
    tmp = Path(tmp_name)
    # mkstemp makes the file private (0600); output files get the usual umask-based mode.
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o666 & ~umask)
    try:
        yield tmp
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()


def write_netcdf(dataset, path: str | os.PathLike, **kwargs) -> Path:
    """Write an xarray Dataset to netCDF4 atomically; returns the final path."""
    path = Path(path)
    with atomic_path(path) as tmp:
        dataset.to_netcdf(tmp, engine="netcdf4", **kwargs)
    return path


def write_text(text: str, path: str | os.PathLike) -> Path:
    """Write text atomically; returns the final path."""
    path = Path(path)
    with atomic_path(path) as tmp:
        tmp.write_text(text)
    return path


def read_npz(path: str | os.PathLike, what: str, remedy: str = "start again without --resume") -> dict:
    """All arrays of the ``.npz`` file ``path`` (no pickles), read at once.

    Raises
    ------
    ConfigError
        If it is missing, truncated or not an npz archive (a zip of .npy arrays): naming the
        file, ``what`` it should hold and the ``remedy``.
    """
    import zipfile

    import numpy as np

    from wavebase.errors import ConfigError

    try:
        with np.load(path, allow_pickle=False) as archive:
            return {name: archive[name] for name in archive.files}
    except (OSError, ValueError, EOFError, KeyError, zipfile.BadZipFile) as exc:
        raise ConfigError(f"{path}: cannot read {what} ({type(exc).__name__}: {exc}; truncated by a full disk "
                          f"or a crash?); {remedy}") from None


def refuse_to_replace_input(source, target, text: str, option: str = "--out") -> None:
    """Refuse to write ``text`` to ``target`` when ``target`` is the input file ``source`` and
    holds something else (the user's own file, its comments and unresolved settings): a run
    writes its resolved copy of the input there, which would replace it.

    Raises
    ------
    ConfigError
        Naming the file and what to do instead.
    """
    from wavebase.errors import ConfigError

    source, target = Path(source), Path(target)
    if not (source.is_file() and target.exists() and source.resolve() == target.resolve()):
        return
    if source.read_text() != text:
        raise ConfigError(f"{target}: this is the input file itself, and the run writes its resolved copy there, "
                          f"which would replace it; copy the file elsewhere or choose another {option}")
