"""Load a script of the repository (benchmarks/, data/) as a module, for tests that reuse
its set-ups or generators (tests only)."""

from __future__ import annotations

import importlib.util
from pathlib import Path
from types import ModuleType

ROOT = Path(__file__).resolve().parents[1]


def load_script(relative_path: str) -> ModuleType:
    """The module of ``ROOT / relative_path`` (e.g. ``"benchmarks/hindcast_growth_curves.py"``),
    executed afresh, under the file's stem as its name."""
    path = ROOT / relative_path
    spec = importlib.util.spec_from_file_location(path.stem, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module
