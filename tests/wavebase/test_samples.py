"""The sample data ship with the package (issue 14, item 9): every package and every data file
is in the wheel's list, and inputs that name a shipped sample are found from any folder.
(.ci/run builds the wheel, installs it in a fresh environment and runs the chain there.)"""

import tomllib
from fnmatch import fnmatch
from pathlib import Path

from wavebase.samples import resolve_input, sample_data, sample_path
from wavechain.chain_file import DEFAULT_CHAIN

ROOT = Path(__file__).resolve().parents[2]
PYPROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]


def test_every_package_is_listed_for_the_wheel():
    found = {".".join(p.parent.relative_to(ROOT).parts) for p in ROOT.glob("*/**/__init__.py")
             if p.parent.relative_to(ROOT).parts[0] not in ("tests", "data", "build", "notebooks")
             and not any(part.startswith(".") for part in p.parts)}
    listed = set(PYPROJECT["packages"]) - {"wavebase.sample_data"}
    assert found == listed


def test_every_sample_file_is_package_data():
    patterns = PYPROJECT["package-data"]["wavebase.sample_data"]
    assert PYPROJECT["package-dir"]["wavebase.sample_data"] == "data"
    for path in (ROOT / "data").rglob("*"):
        rel = path.relative_to(ROOT / "data").as_posix()
        if path.is_dir() or path.suffix == ".py" or "__pycache__" in rel:
            continue  # modules ship as modules of the package
        assert any(fnmatch(rel, p) and rel.count("/") == p.count("/") for p in patterns), rel


def test_samples_are_found_from_any_folder(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert sample_data().resolve() == (ROOT / "data").resolve()
    assert DEFAULT_CHAIN.is_file()
    assert resolve_input("dam_break") == sample_path("cases/dam_break.toml")
    assert resolve_input("data/cases/hydrostatic.toml") == sample_path("cases/hydrostatic.toml")
    assert resolve_input("data/sicily_storm/case.toml", folder=".") == sample_path("sicily_storm/case.toml")
    assert resolve_input("no_such_case") == Path("no_such_case")  # left for the caller to report
    mine = tmp_path / "dam_break.toml"
    mine.write_text("name = 'mine'\n")
    assert resolve_input("dam_break.toml") == Path("dam_break.toml")  # the user's own file wins
