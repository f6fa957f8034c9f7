"""The sample data that ship with wavechain: the repository's ``data/`` folder (the sample
storm, the default chain file, the flume cases, published measurements), installed as the
package data of ``wavebase.sample_data`` (pyproject ``[tool.setuptools.package-dir]``), so
that a wheel install finds them as a source checkout does.

A case or chain argument that names no existing file is looked up here:
``wavechain flume dam_break`` runs ``data/cases/dam_break.toml``, and ``data/cases/dam_break.toml``
typed outside the repository finds the shipped copy.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

__all__ = ["sample_data", "sample_path", "resolve_input"]


def sample_data() -> Path:
    """The folder of the shipped sample data."""
    return Path(str(resources.files("wavebase.sample_data")))


def sample_path(relative: str) -> Path:
    """A shipped sample file, ``relative`` to ``data/`` (e.g. ``"cases/dam_break.toml"``)."""
    return sample_data() / relative


def resolve_input(path, folder: str = "cases") -> Path:
    """``path`` if it exists; else the shipped file it names: ``data/<...>`` or ``<...>``
    relative to ``data/``, or a bare name in ``data/<folder>/`` (``.toml`` added); else
    ``path`` unchanged (the caller reports it missing)."""
    path = Path(path)
    if path.exists():
        return path
    parts = path.parts[1:] if path.parts[:1] == ("data",) else path.parts
    candidates = [sample_path(str(Path(*parts)))] if parts else []
    if len(path.parts) == 1:
        candidates.append(sample_path(f"{folder}/{path.name}" + ("" if path.suffix else ".toml")))
    for candidate in candidates:
        if candidate.is_file():
            return candidate
    return path
