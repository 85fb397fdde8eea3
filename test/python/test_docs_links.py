"""Every link in the README and docs/ resolves to a file inside the repository: the docs stand
on their own (no link to web pages, to files outside the checkout, or to a missing file)."""
import pathlib
import re

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
LINK = re.compile(r"\[[^\]]*\]\(([^)\s]+)\)")


@pytest.mark.parametrize("doc", DOCS, ids=lambda p: p.name)
def test_links_stay_inside_the_repository(doc):
    bad = []
    for target in LINK.findall(doc.read_text(encoding="utf-8")):
        if target.startswith("#"):
            continue
        if re.match(r"^[a-z]+:", target):
            bad.append(f"{target}: leaves the repository")
            continue
        path = (doc.parent / target.split("#", 1)[0]).resolve()
        if ROOT not in path.parents and path != ROOT:
            bad.append(f"{target}: outside the repository")
        elif not path.exists():
            bad.append(f"{target}: no such file")
    assert not bad, f"{doc.relative_to(ROOT)}: " + "; ".join(bad)


def test_no_file_names_a_document_outside_the_repository():
    names = ("BENCH.md", "DESIGN.md", "STYLE.md")
    hits = [f"{p.relative_to(ROOT)}" for p in ROOT.rglob("*")
            if p.is_file() and p.suffix in (".py", ".md", ".yaml", ".cpp", ".h", ".launch")
            and not {".venv", "build", ".git"} & set(p.relative_to(ROOT).parts)
            and p.name != "test_docs_links.py"
            and any(n in p.read_text(encoding="utf-8", errors="replace") for n in names)]
    assert not hits, hits
