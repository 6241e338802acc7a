"""Packaging and docs: the data lookup, a repository that speaks only of itself, README's links and example.

The wheel itself is built and installed by ``.ci/run`` (too slow for the test suite).
"""

from __future__ import annotations

import ast
import re
import shutil
import subprocess
from pathlib import Path

import pytest
import yaml

from fibo_qp import data
from fibo_qp.bench import BENCH_DIR
from fibo_qp.robot import MODELS_DIR, available_robots
from fibo_qp.text.glyphs import LETTERS_DIR, load_glyph, load_glyphs

ROOT = Path(__file__).resolve().parents[1]
# Names of files that are not in the repository (written in two parts, so that this file does not name them).
OUTSIDE = ("CONTRACT" + ".md", "DESIGN" + ".md", "STYLE" + ".md", "../" + "shared", "/work/" + "shared")
TEXT_SUFFIXES = {".py", ".md", ".toml", ".yaml", ".yml", ".txt", ".cfg", ".xml", ".json", ".csv", ""}
LINK = re.compile(r"\]\(([^)\s]+)\)")


def test_lookup_finds_the_checkouts_folders() -> None:
    assert data.data_dir("models") == MODELS_DIR == ROOT / "models"
    assert data.data_dir("letters") == LETTERS_DIR == ROOT / "letters"
    assert data.data_dir("benchmarks") == BENCH_DIR == ROOT / "benchmarks"
    assert {"lab_arm", "ur5e"} <= set(available_robots())
    glyphs = load_glyphs()
    assert set("ABCDEFGHIJKLMNOPQRSTUVWXYZ ") <= set(glyphs)
    assert (BENCH_DIR / "bench_ik_step.py").is_file()


def test_lookup_prefers_the_packaged_copy(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    package = tmp_path / "site" / "fibo_qp"
    (package / "letters").mkdir(parents=True)
    (tmp_path / "site" / "letters").mkdir()
    (tmp_path / "site" / "models").mkdir()
    monkeypatch.setattr(data, "PACKAGE_DIR", package)
    assert data.data_dir("letters") == package / "letters"  # a wheel: the copy inside the package
    assert data.data_dir("models") == tmp_path / "site" / "models"  # a checkout: the folder beside the package
    assert data.data_dir("benchmarks") == package / "benchmarks"  # neither: where it was expected
    with pytest.raises(ValueError, match="data folder must be one of"):
        data.data_dir("fonts")


def test_the_build_maps_every_data_folder() -> None:
    tree = ast.parse((ROOT / "hatch_build.py").read_text())
    folders = next(
        ast.literal_eval(node.value)
        for node in ast.walk(tree)
        if isinstance(node, ast.Assign) and any(getattr(t, "id", "") == "DATA_FOLDERS" for t in node.targets)
    )
    assert tuple(folders) == data.FOLDERS
    assert 'path = "hatch_build.py"' in (ROOT / "pyproject.toml").read_text()


def _repository_files() -> list[Path]:
    """The tracked files (git), or every file of the tree but caches and outputs when git is not there."""
    if shutil.which("git") and (ROOT / ".git").exists():
        out = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True, check=True).stdout
        return [ROOT / line for line in out.splitlines() if (ROOT / line).is_file()]
    skip = {".git", "__pycache__", ".pytest_cache", ".mypy_cache", ".ruff_cache", ".hypothesis", "out", "build", "dist"}
    return [p for p in ROOT.rglob("*") if p.is_file() and not skip & set(p.relative_to(ROOT).parts)]


def test_no_file_refers_outside_the_repository() -> None:
    files = [p for p in _repository_files() if p.suffix in TEXT_SUFFIXES]
    assert len(files) > 50
    found = []
    for path in files:
        try:
            text = path.read_text(encoding="utf-8")
        except UnicodeDecodeError:
            continue
        found += [f"{path.relative_to(ROOT)}: {name}" for name in OUTSIDE if name in text]
    assert not found, found


def _links(path: Path) -> list[str]:
    return [link for link in LINK.findall(path.read_text()) if "://" not in link and not link.startswith("#")]


def test_readme_links_the_docs_and_every_link_exists() -> None:
    links = _links(ROOT / "README.md")
    docs = {link for link in links if link.startswith("docs/") and link.endswith(".md")}
    expected = {"cli", "letters", "canvas", "outputs", "via-points", "bench", "python-api", "fonts-svg", "rosbag"}
    assert docs >= {f"docs/{name}.md" for name in expected}
    for link in links:
        assert (ROOT / link.split("#")[0]).exists(), f"README.md links {link}, which does not exist"


def test_links_between_docs_exist() -> None:
    pages = sorted((ROOT / "docs").glob("*.md"))
    assert len(pages) >= 9
    for page in pages:
        for link in _links(page):
            assert (page.parent / link.split("#")[0]).exists(), f"{page.name} links {link}, which does not exist"


def test_readme_letter_example_is_the_glyph_it_names(tmp_path: Path) -> None:
    readme = (ROOT / "README.md").read_text()
    section = readme.split("## Letter files", 1)[1]
    block = section.split("```yaml\n", 1)[1].split("```", 1)[0]
    example = yaml.safe_load(block)
    name = f"{example['name']}.yaml"
    (tmp_path / name).write_text(block)
    shown, real = load_glyph(tmp_path / name), load_glyph(LETTERS_DIR / name)
    assert (shown.name, shown.advance, shown.strokes) == (real.name, real.advance, real.strokes)
