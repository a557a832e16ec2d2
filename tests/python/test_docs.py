"""The documentation stands alone (issue 25): nothing the repository ships points outside
it, and every reference into docs/ lands on something that exists.

- No tracked text file names `../shared` (the paper and product contract the project
  started from, which are not in the repository) or a section of that contract
  (`SPEC §N`); the model as we read the paper is docs/MODEL.md.
- Every `docs/MODEL.md §N` (or `§N.M`) cited anywhere is a section heading of MODEL.md.
- Every relative Markdown link of README.md and docs/*.md names an existing file, and
  its `#anchor` a heading of that file (GitHub's anchor rule).
"""
import pathlib
import re
import subprocess

import pytest

from conftest import ROOT

DOCS = ROOT / "docs"
LINK = re.compile(r"\]\((?P<target>[^)\s]+)\)")
SECTION_REF = re.compile(r"docs/MODEL\.md §(?P<section>\d+(?:\.\d+)?)")


def tracked_text_files():
    try:
        out = subprocess.run(["git", "ls-files", "-z"], cwd=ROOT, capture_output=True, check=True).stdout
    except (OSError, subprocess.CalledProcessError) as e:
        pytest.skip(f"not a git checkout ({e}): the tracked files are unknown")
    for name in out.decode().split("\0"):
        path = ROOT / name
        if name and path.is_file():
            try:
                yield name, path.read_text(encoding="utf-8")
            except UnicodeDecodeError:
                continue  # binary


def anchor(heading):
    """GitHub's anchor of a Markdown heading: lower case, punctuation dropped, spaces to
    hyphens."""
    text = heading.strip().lower().replace("`", "")
    text = re.sub(r"[^\w\- ]", "", text)
    return text.replace(" ", "-")


def headings(path):
    return [line.lstrip("#").strip() for line in path.read_text(encoding="utf-8").splitlines()
            if re.match(r"#{1,6} ", line)]


def test_nothing_points_outside_the_repository():
    outside = [(name, n, line.strip()) for name, text in tracked_text_files()
               if name != "tests/python/test_docs.py"
               for n, line in enumerate(text.splitlines(), 1)
               if "../shared" in line or re.search(r"\bSPEC §", line)]
    assert not outside, "references outside the repository (use docs/MODEL.md):\n" + "\n".join(
        f"{name}:{n}: {line}" for name, n, line in outside)


def test_cited_model_sections_exist():
    numbers = {m.group(1) for h in headings(DOCS / "MODEL.md") if (m := re.match(r"(\d+(?:\.\d+)?)\.?\s", h))}
    assert {"2", "3", "4", "4.5", "5", "6", "7"} <= numbers, sorted(numbers)
    cited = [(name, m["section"]) for name, text in tracked_text_files() for m in SECTION_REF.finditer(text)]
    assert cited, "nothing cites docs/MODEL.md by section: is SECTION_REF right?"
    missing = [(name, s) for name, s in cited if s not in numbers]
    assert not missing, f"cited sections MODEL.md does not have: {missing}"


@pytest.mark.parametrize("doc", ["README.md", *[f"docs/{p.name}" for p in sorted(DOCS.glob("*.md"))]])
def test_relative_links_land(doc):
    source = ROOT / doc
    broken = []
    for m in LINK.finditer(source.read_text(encoding="utf-8")):
        target = m["target"]
        if re.match(r"[a-z]+:", target):
            continue  # https:, mailto:
        file, _, fragment = target.partition("#")
        path = (source.parent / file).resolve() if file else source
        if not path.exists():
            broken.append(f"{target}: no such file")
        elif fragment and path.suffix == ".md" and fragment not in {anchor(h) for h in headings(path)}:
            broken.append(f"{target}: no heading with that anchor in {path.relative_to(ROOT)}")
    assert not broken, f"{doc}: " + "; ".join(broken)
