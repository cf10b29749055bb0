"""Repository hygiene: references to docs/spec.md resolve, nothing points outside the
repository, no tracker numbers in comments or docs, and the docs' relative links exist.

These tests read the source tree (the git checkout this file belongs to), not the
installed package.
"""

from __future__ import annotations

import re
import subprocess
from functools import lru_cache
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SPEC_PAGE = ROOT / "docs" / "spec.md"

# Text files whose spec references are checked.
REF_SUFFIXES = {".rs", ".py", ".pyi", ".toml", ".md", ".sh", ".txt"}

# `docs/spec.md §5`, `§2-3`, `§2-4`, `§6.1-§6.4` (hyphen or en dash).
SECTION = r"\d+(?:\.\d+)*"
SPEC_REF = re.compile(rf"spec\.md\s+§({SECTION})(?:\s*[-–]\s*§?({SECTION}))?")
HEADING = re.compile(rf"^#{{2,6}}\s+§({SECTION})\s", re.MULTILINE)

# Built in pieces so that this file does not match its own patterns.
_UPPER = "SP" + "EC"
OUTSIDE = [
    re.compile(re.escape("../" + "shared")),
    re.compile(re.escape(_UPPER + ".md")),
    re.compile(re.escape("seed" + "/paper")),
    re.compile(r"\b" + _UPPER + r"\b"),
]
TRACKER_NUMBER = re.compile(r"\b(?:issue|item)s?\s+#?\d", re.IGNORECASE)

# `[text](target)` or `[text](target "title")`; images too.
MD_LINK = re.compile(r"\[[^\]]*\]\(\s*<?([^)\s>]+)>?(?:\s+\"[^\"]*\")?\s*\)")
FENCE = re.compile(r"^(```|~~~).*?^\1[^\n]*$", re.MULTILINE | re.DOTALL)

REQUIRED_HEADINGS = [
    "## §1 Conventions",
    "## §2 Vehicle and rotors",
    "## §3 Payload",
    "## §4 Integration",
    "## §5 Controllers",
    "## §6 Scenarios",
    "### §6.1 Step",
    "### §6.2 Square",
    "### §6.3 Constant disturbance",
    "### §6.4 Intermittent disturbances",
    "## §7 Metrics",
]


@lru_cache(maxsize=1)
def tracked_files() -> tuple[Path, ...]:
    """Every file git tracks in this checkout that exists on disk."""
    out = subprocess.run(
        ["git", "ls-files", "-z"], cwd=ROOT, check=True, capture_output=True
    ).stdout.decode()
    files = tuple(ROOT / name for name in out.split("\0") if name)
    assert files, f"git ls-files found nothing under {ROOT}"
    return tuple(f for f in files if f.is_file())


def read_text(path: Path) -> str | None:
    """The file's text, or None for a binary file."""
    data = path.read_bytes()
    if b"\0" in data:
        return None
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError:
        return None


def text_files(suffixes: set[str] | None = None) -> list[tuple[Path, str]]:
    out = []
    for path in tracked_files():
        if suffixes is not None and path.suffix not in suffixes:
            continue
        text = read_text(path)
        if text is not None:
            out.append((path, text))
    return out


def spec_refs(text: str) -> list[tuple[int, str, list[str]]]:
    """(line, reference as written, sections it needs) for each spec.md reference."""
    refs = []
    for m in SPEC_REF.finditer(text):
        line = text.count("\n", 0, m.start()) + 1
        needs = [m.group(1)] + ([m.group(2)] if m.group(2) else [])
        refs.append((line, m.group(0), needs))
    return refs


def spec_headings() -> set[str]:
    return set(HEADING.findall(SPEC_PAGE.read_text(encoding="utf-8")))


def hits(pattern: re.Pattern[str], text: str) -> list[tuple[int, str]]:
    return [
        (i, line.strip())
        for i, line in enumerate(text.splitlines(), start=1)
        if pattern.search(line)
    ]


def relative_links(text: str) -> list[str]:
    """Link targets of a Markdown text that are paths (no URL, no bare anchor), without
    their anchors. Fenced code blocks are not Markdown and are skipped."""
    out = []
    for target in MD_LINK.findall(FENCE.sub("", text)):
        if re.match(r"^[a-zA-Z][a-zA-Z0-9+.-]*:", target) or target.startswith("#"):
            continue
        path = target.split("#", 1)[0]
        if path:
            out.append(path)
    return out


def rel(path: Path) -> str:
    return path.relative_to(ROOT).as_posix()


# -- the checkers themselves, on planted input --------------------------------------------


def test_checkers_catch_planted_violations() -> None:
    assert spec_refs("see docs/spec.md §2-4 and spec.md §6.1-§6.4, spec.md §5's") == [
        (1, "spec.md §2-4", ["2", "4"]),
        (1, "spec.md §6.1-§6.4", ["6.1", "6.4"]),
        (1, "spec.md §5", ["5"]),
    ]
    assert spec_refs("docs/spec.md §2–3") == [(1, "spec.md §2–3", ["2", "3"])]
    planted_outside = [
        "../" + "shared/spec",
        _UPPER + ".md",
        "the " + "seed" + "/paper.md",
        "as " + _UPPER + " says",
    ]
    for text in planted_outside:
        assert any(p.search(text) for p in OUTSIDE), text
    for text in ["specification", "Spec", "AdaptiveForm::Spec", "spec.md"]:
        assert not any(p.search(text) for p in OUTSIDE), text
    issue, item = "Iss" + "ue", "it" + "em"
    for text in [f"# see {issue} 12", f"({item} 3)", f"{issue}s #4", f"{item.upper()} 7"]:
        assert TRACKER_NUMBER.search(text), text
    for text in ["this issue is known", "items[0]", "issue_3"]:
        assert not TRACKER_NUMBER.search(text), text
    md = "[a](x.md) [b](y.md#part) [c](https://e.org) [d](#top)\n```\n[e](z.md)\n```\n"
    assert relative_links(md) == ["x.md", "y.md"]


# -- the repository ------------------------------------------------------------------------


def test_spec_page_has_the_cited_headings() -> None:
    lines = SPEC_PAGE.read_text(encoding="utf-8").splitlines()
    missing = [h for h in REQUIRED_HEADINGS if h not in lines]
    assert not missing, f"docs/spec.md lacks the headings {missing}"


def test_every_spec_reference_resolves() -> None:
    headings = spec_headings()
    bad, count = [], 0
    for path, text in text_files(REF_SUFFIXES):
        for line, ref, needs in spec_refs(text):
            count += 1
            absent = [n for n in needs if n not in headings]
            if absent:
                bad.append(f"{rel(path)}:{line}: {ref} (no heading §{', §'.join(absent)})")
    assert count > 0, "found no docs/spec.md references at all: the pattern is broken"
    assert not bad, "references to missing sections of docs/spec.md:\n" + "\n".join(bad)


def test_nothing_points_outside_the_repository() -> None:
    outside = re.compile("|".join(p.pattern for p in OUTSIDE))
    bad = [
        f"{rel(path)}:{line}: {content}"
        for path, text in text_files()
        for line, content in hits(outside, text)
    ]
    assert not bad, "references to files outside the repository:\n" + "\n".join(bad)


def test_no_tracker_numbers_in_comments_or_docs() -> None:
    bad = [
        f"{rel(path)}:{line}: {content}"
        for path, text in text_files()
        for line, content in hits(TRACKER_NUMBER, text)
    ]
    assert not bad, (
        "say what the code does and why, not which tracker entry asked for it:\n" + "\n".join(bad)
    )


def test_markdown_links_point_to_existing_files() -> None:
    pages = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
    assert SPEC_PAGE in pages
    bad, count = [], 0
    for page in pages:
        for target in relative_links(page.read_text(encoding="utf-8")):
            count += 1
            if not (page.parent / target).exists():
                bad.append(f"{rel(page)}: ({target})")
    assert count > 0, "found no relative links at all: the pattern is broken"
    assert not bad, "links to files that do not exist:\n" + "\n".join(bad)
