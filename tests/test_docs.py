"""The README and docs/*.md point at files and sections that exist: a moved figure, a renamed
result file or a retitled section breaks the reader's path, so it fails here."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCUMENTS = [ROOT / "README.md", ROOT / "sweeps" / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
LINK = re.compile(r"\]\(([^)\s]+)\)")
REPO_PATH = re.compile(r"\b((?:benchmarks/results|docs)/[\w.\-]+\.(?:json|png|md))\b")
FENCE = re.compile(r"^```.*?^```", re.S | re.M)


def github_anchor(heading: str) -> str:
    """The fragment GitHub gives a heading: lower case, punctuation dropped, spaces to hyphens."""
    return re.sub(r"[^\w\- ]", "", heading.strip().lower()).replace(" ", "-")


def anchors(document: Path) -> set[str]:
    prose = FENCE.sub("", document.read_text())
    return {github_anchor(m) for m in re.findall(r"^#{1,6} (.+)$", prose, re.M)}


@pytest.mark.parametrize("document", DOCUMENTS, ids=lambda p: p.relative_to(ROOT).as_posix())
def test_links_resolve(document: Path) -> None:
    broken = []
    for target in LINK.findall(document.read_text()):
        if re.match(r"[a-z]+://", target):
            continue
        path, _, fragment = target.partition("#")
        file = (document.parent / path).resolve() if path else document
        if not file.exists():
            broken.append(target)
        elif fragment and file.suffix == ".md" and fragment not in anchors(file):
            broken.append(target)
    assert not broken, f"{document.name}: links to nothing: {broken}"


@pytest.mark.parametrize("document", DOCUMENTS, ids=lambda p: p.relative_to(ROOT).as_posix())
def test_named_result_files_and_figures_exist(document: Path) -> None:
    named = set(REPO_PATH.findall(document.read_text()))
    # docs/STEM.png stands for "the file named by result=" in the benchmarks' descriptions
    missing = sorted(p for p in named if "STEM" not in p and not (ROOT / p).exists())
    assert not missing, f"{document.name} names files that are not in the repository: {missing}"


def test_anchor_rule_matches_github() -> None:
    assert github_anchor("The 10 % recipe on a second seed") == "the-10--recipe-on-a-second-seed"
    assert github_anchor("Tracking weighted (`go2_drift_track3`): CART's") == "tracking-weighted-go2_drift_track3-carts"
