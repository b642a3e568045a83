"""Every citation in the repository can be checked by its reader.

Rule (the project's): code, docstrings, comments, tests, configurations and documents cite published sources or the
project's own references in ``docs/`` — never a file outside the repository (notes kept beside the project, a
shared folder, an issue tracker's number). These tests read every tracked text file:

* no reference to a document outside the repository (the names of the project's former external notes, paths into a
  shared folder, "issue <number>"), reported as ``path:line: text``;
* every citation of ``docs/<name>.md`` (optionally with ``§<section>``) names an existing document and, where a
  section is given, an existing heading of it (its number, e.g. ``§6``, or the beginning of its title);
* ``docs/README.md`` indexes every document of ``docs/``, and each document ends with its published sources.
"""

from __future__ import annotations

import re
import subprocess
from collections.abc import Iterable
from functools import lru_cache
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"

#: Patterns of a reference to a document outside the repository. The names are assembled from parts so that this
#: file does not match itself.
OUTSIDE = [
    re.compile(r"\b" + "VALIDATION" + r"(?:\.md\b|\s*§)"),
    re.compile(r"\b" + "DESIGN" + r"\.md\b"),
    re.compile(r"\b" + "RING" + "-NOTES" + r"\b"),
    re.compile(r"\b" + "CASADI" + "-NOTES" + r"\b"),
    re.compile(r"(?<![\w.-])" + "reference" + "/"),
    re.compile("/work" + "/shared"),
    re.compile(r"(?<![\w-])" + "shared" + "/"),
    re.compile(r"(?i)\b" + "issue" + r"\s+\d+"),
]

#: A citation of a project document: ``docs/<name>.md`` anywhere, or a relative link ``](<name>.md)`` inside docs/,
#: optionally followed by ``, §<section>``; the section ends at , ; : ( ) ` * " a line end or a full stop.
CITATION = re.compile(
    r'(?:docs/|\]\()(?P<name>[A-Za-z0-9_-]+\.md)\)?(?:,?\s*§\s*(?P<section>[^,;:()`*"\n]+?))?(?=[,;:()`*"\n]|\.(?:\s|$)|$)'
)


@lru_cache(maxsize=1)
def tracked_text_files() -> tuple[tuple[str, str], ...]:
    """(path relative to the root, text) of every tracked file that is UTF-8 text (git; without git: a walk)."""
    try:
        listed = subprocess.run(["git", "ls-files", "-z"], cwd=ROOT, capture_output=True, check=True).stdout
        paths = [p for p in listed.decode().split("\0") if p]
    except (OSError, subprocess.CalledProcessError):
        skip = {".git", "__pycache__", ".pytest_cache", "build", "dist"}
        paths = [
            str(p.relative_to(ROOT)) for p in ROOT.rglob("*")
            if p.is_file() and not any(part in skip or part.endswith(".egg-info") for part in p.relative_to(ROOT).parts)
        ]
    files = []
    for path in sorted(paths):
        try:
            data = (ROOT / path).read_bytes()
        except OSError:  # listed but deleted in the working tree
            continue
        if b"\0" in data:
            continue
        try:
            files.append((path, data.decode("utf-8")))
        except UnicodeDecodeError:
            continue
    return tuple(files)


def outside_references(files: Iterable[tuple[str, str]]) -> list[str]:
    """``path:line: text`` of every line matching an :data:`OUTSIDE` pattern."""
    found = []
    for path, text in files:
        for number, line in enumerate(text.splitlines(), start=1):
            if any(pattern.search(line) for pattern in OUTSIDE):
                found.append(f"{path}:{number}: {line.strip()}")
    return found


def headings(name: str) -> list[str]:
    """The markdown headings of ``docs/<name>``, without the leading #'s."""
    return [line.lstrip("#").strip() for line in (DOCS / name).read_text().splitlines() if line.startswith("#")]


def sections_cited(section: str | None) -> list[str]:
    """The sections a citation names: its numbers (``§3 and §6`` → 3, 6), or else the start of a title."""
    if not section:
        return []
    if section.strip()[0].isdigit():
        return re.findall(r"(?:^|§)\s*(\d+(?:\.\d+)*)", section.strip())
    return [section.strip()]


def section_exists(name: str, section: str) -> bool:
    """True if ``docs/<name>`` has a heading numbered ``section`` or whose title starts with it (any case)."""
    wanted = section.strip().rstrip(".").lower()
    for heading in headings(name):
        number, _, title = heading.partition(" ")
        if number.rstrip(".") == wanted:
            return True
        if heading.lower().startswith(wanted) or (number.rstrip(".").replace(".", "").isdigit()
                                                  and title.lower().startswith(wanted)):
            return True
    return False


def test_patterns_catch_the_forms_in_use():
    """The patterns flag each form of outside reference and leave the project's own citations alone."""
    flagged = ["(" + "VALIDATION" + ".md §6.2)", "VALIDATION" + " §5.1", "see " + "DESIGN" + ".md",
               "RING" + "-NOTES" + ".md", "CASADI" + "-NOTES" + ".md", "reference" + "/x.md", "/work" + "/shared",
               "shared" + "/" + "seed", "Issue" + " 6 targets", "(" + "issue" + " 5)"]
    clean = ["docs/validation.md, §6", "docs/ring-notes.md, §Basis", "-shared", "casadi issue #2959",
             "cross-reference", "a shared folder", "VALIDATION of the model"]
    assert all(any(p.search(text) for p in OUTSIDE) for text in flagged), flagged
    assert not any(any(p.search(text) for p in OUTSIDE) for text in clean), clean
    assert outside_references([("x.py", "a\n# " + "DESIGN" + ".md says\n")]) == ["x.py:2: # " + "DESIGN" + ".md says"]


def test_citation_parser_reads_documents_and_sections():
    """Citations parse to (document, section), and sections resolve by number or by the start of a title."""
    def parsed(text: str) -> list[tuple[str, str]]:
        return [(m.group("name"), (m.group("section") or "").strip()) for m in CITATION.finditer(text)]

    assert parsed("see docs/derivations.md, §Ring strains. Then") == [("derivations.md", "Ring strains")]
    assert parsed("(docs/validation.md, §4.2; Blevins 2016)") == [("validation.md", "4.2")]
    assert parsed("[x](ring-notes.md), §Basis and more") == [("ring-notes.md", "Basis and more")]
    assert parsed("(docs/derivations.md, §End springs: with equal densities)") == [("derivations.md", "End springs")]
    assert parsed('"docs/numerics.md"') == [("numerics.md", "")]
    assert section_exists("derivations.md", "Ring strains") and section_exists("derivations.md", "quadratic forms")
    assert section_exists("validation.md", "4.2") and section_exists("paper-gaps.md", "6")
    assert section_exists("validation.md", "Lin & Parker") and section_exists("ring-notes.md", "Basis")
    assert not section_exists("derivations.md", "Ring stresses") and not section_exists("validation.md", "12")
    assert sections_cited("3 and §6") == ["3", "6"] and sections_cited("6 and check the rest") == ["6"]
    assert sections_cited("Basis and conditioning") == ["Basis and conditioning"] and sections_cited(None) == []


def test_docs_cite_nothing_outside_the_repository():
    """The project's own references (docs/) contain no reference to a file outside the repository."""
    found = outside_references([(p, t) for p, t in tracked_text_files() if p.startswith("docs/")])
    assert not found, "\n".join(found)


def test_no_reference_to_a_file_outside_the_repository():
    """No tracked source, configuration, test or document cites a file outside the repository."""
    found = outside_references(tracked_text_files())
    assert not found, f"{len(found)} reference(s) to files outside the repository:\n" + "\n".join(found)


def test_citations_of_docs_name_existing_documents_and_sections():
    """Every ``docs/<name>.md[, §section]`` citation (and every relative link inside docs/) resolves."""
    broken = []
    for path, text in tracked_text_files():
        relative_links = path.startswith("docs/")
        for number, line in enumerate(text.splitlines(), start=1):
            for match in CITATION.finditer(line):
                if match.group(0).startswith("](") and not relative_links:
                    continue
                name, section = match.group("name"), match.group("section")
                if not (DOCS / name).is_file():
                    broken.append(f"{path}:{number}: no document docs/{name}")
                    continue
                for wanted in sections_cited(section):
                    if not section_exists(name, wanted):
                        broken.append(f"{path}:{number}: docs/{name} has no section '§{wanted}'")
    assert not broken, "\n".join(broken)


def test_docs_index_lists_every_document_and_each_gives_its_sources():
    """docs/README.md links every document of docs/; every document ends with a 'Sources' section."""
    documents = sorted(p.name for p in DOCS.glob("*.md") if p.name != "README.md" and not p.name.startswith("."))
    index = (DOCS / "README.md").read_text()
    assert documents, "docs/ holds no documents"
    assert [d for d in documents if f"]({d})" not in index] == []
    assert [d for d in documents if "Sources" not in headings(d)] == []
