"""The docs made from the code are current (the scenario reference, the diagram's DOT), every
study has its page with its command, links resolve, and no page speaks of how the work was
organised."""

import importlib
import json
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from drake_landing.scenario.reference import render_reference, undocumented_keys

REPO = Path(__file__).resolve().parents[1]
DOCS = REPO / "docs"
PAGES = sorted(DOCS.glob("*.md"))


def test_the_scenario_reference_is_current():
    assert (DOCS / "scenario_reference.md").read_text() == render_reference(), (
        "docs/scenario_reference.md is stale: run python docs/generate.py")


def test_every_scenario_key_has_a_meaning():
    assert undocumented_keys() == []


@pytest.mark.slow
def test_the_diagram_dot_is_the_built_diagram():
    """In a fresh process: the DOT of the default scenario's diagram, as generated."""
    proc = subprocess.run([sys.executable, "-c", "import sys; sys.path.insert(0, 'docs'); "
                           "import generate; sys.stdout.write(generate.diagram_dot())"],
                          cwd=REPO, capture_output=True, text=True, timeout=300, check=True)
    assert proc.stdout == (DOCS / "diagram.dot").read_text(), (
        "docs/diagram.dot is stale: run python docs/generate.py")


def test_the_diagram_picture_reads_at_a_page_width(tmp_path):
    """Top to bottom, the blocks as the subpackages are, the loggers folded into one note,
    and drawn no wider than a page holds (Drake's own layout: a 4305 x 558 strip)."""
    text = (DOCS / "diagram.dot").read_text()
    assert "rankdir=TB" in text and "VectorLogSink" not in text and "6 loggers" in text
    for block in ("world", "vehicle", "camera", "cue_pose", "estimation", "control", "flight",
                  "monitor"):
        assert f"cluster_{block}" in text, block
    if shutil.which("dot") is None:
        pytest.skip("Graphviz's dot is not installed")
    png = tmp_path / "diagram.png"
    subprocess.run(["dot", "-Tpng", "-Gdpi=72", str(DOCS / "diagram.dot"), "-o", str(png)],
                   check=True)
    import cv2
    height, width = cv2.imread(str(png)).shape[:2]
    assert width <= 1400 and width / height < 1.5, (width, height)  # measured 1221 x 1018


def test_the_api_reference_is_current():
    sys.path.insert(0, str(DOCS))
    try:
        import generate
    finally:
        sys.path.remove(str(DOCS))
    assert generate.api_reference() == (DOCS / "api.md").read_text(), (
        "docs/api.md is stale: run python docs/generate.py")
    for system in generate.leaf_systems():  # each LeafSystem says its ports
        module, name = system.rsplit(".", 1)
        doc = getattr(importlib.import_module(module), name).__doc__ or ""
        assert ".. pydrake_system::" in doc, f"{system} has no ports block"


@pytest.mark.slow
def test_the_docs_site_builds_without_a_warning(tmp_path):
    """Sphinx with MyST, warnings as errors: a broken link, a page no toctree reaches, a bad
    reference or a docstring that is not valid reST fails the build."""
    proc = subprocess.run([sys.executable, "-m", "sphinx", "-W", "--keep-going", "-q", "-b",
                           "html", str(DOCS), str(tmp_path / "site")],
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    site = tmp_path / "site"
    for page in sorted(DOCS.glob("*.md")):
        assert (site / f"{page.stem}.html").is_file(), page.name
    sys.path.insert(0, str(DOCS))
    try:
        import generate
    finally:
        sys.path.remove(str(DOCS))
    api = (site / "api.html").read_text()  # every LeafSystem's ports
    assert api.count('class="pydrake-system') >= len(generate.leaf_systems()) >= 24


FIGURE = re.compile(r"!\[[^\]]*\]\((figures/[^)]+\.png)\)")


def _written_by(script: Path, name: str) -> bool:
    """Whether the study script names this output file (its docstring's patterns:
    ``bode_<axis>.png``, ``landing_points_{25,15,5}cm.png``)."""
    for token in re.findall(r"[\w<>{},]+\.png", script.read_text()):
        pattern = re.sub(r"<[^>]+>", r"[^/]+", re.escape(token).replace("\\<", "<")
                         .replace("\\>", ">"))
        pattern = re.sub(r"\\\{([^}]*)\\\}", lambda m: "(" + m.group(1).replace(
            "\\,", "|").replace(",", "|") + ")", pattern)
        if re.fullmatch(pattern, name):
            return True
    return False


def test_every_figure_a_page_shows_is_one_its_study_draws():
    """docs/figures/: each figure a page shows is small, listed in the manifest that
    ``python docs/generate.py --figures`` writes with the command that drew it, that
    command is the page's study, and its script names the file among its outputs."""
    manifest = json.loads((DOCS / "figures" / "manifest.json").read_text())
    shown = set()
    for page in PAGES:
        text = page.read_text()
        for target in FIGURE.findall(text):
            figure = DOCS / target
            assert figure.is_file(), (page.name, target)
            assert figure.stat().st_size <= 150_000, (target, figure.stat().st_size)
            entry = manifest[figure.name]
            assert entry["page"] == page.name, (figure.name, entry)
            script = entry["command"].split()[1]
            assert f"python {script}" in text, (page.name, script)
            assert _written_by(REPO / script, Path(entry["writes"]).name), entry
            shown.add(figure.name)
    kept = {p.name for p in (DOCS / "figures").glob("*.png")}
    assert kept == shown == set(manifest), "a figure kept but not shown, or the reverse"
    studies = [p for p in PAGES if p.read_text().split("\n\n")[1].startswith(
        "`python analysis/")]  # a study's page opens with its command
    assert len(studies) >= 11
    for page in studies:
        assert FIGURE.search(page.read_text()), f"{page.name} shows no figure of its study"
    assert sum((DOCS / "figures" / name).stat().st_size for name in kept) <= 4 * 2**20


def test_every_study_has_a_page_with_its_command():
    text = "\n".join(p.read_text() for p in PAGES)
    for script in sorted((REPO / "analysis").glob("*.py")) + sorted(
            (REPO / "benchmarks").glob("*.py")):
        assert f"{script.parent.name}/{script.name}" in text, f"no page runs {script.name}"


@pytest.mark.parametrize("page", PAGES, ids=lambda p: p.stem)
def test_a_page_links_to_what_exists_and_keeps_history_out(page):
    text = page.read_text()
    for target in re.findall(r"\]\(([^)#]+)\)", text):
        if not target.startswith("http"):
            assert (page.parent / target).exists(), (page.name, target)
    for pattern in (r"\[[A-Z]\]", r"\bsession", r"\bissue\b", r"\bre-?measured\b",
                    r"\bre-run\b"):
        assert not re.search(pattern, text, re.I), (page.name, pattern)
