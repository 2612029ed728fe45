#!/usr/bin/python3
"""Every relative link in README.md and docs/*.md resolves: the file (or folder) exists, and a
`#fragment` names a heading of the target file (GitHub's anchors: lower case, punctuation
dropped, spaces to hyphens). Also: the README stays a guide of at most 400 lines, and no product
text names a tracker issue number.

  test/scripts/doc_links_test.py [--xunit RESULT.xml]

Run by `catkin_make run_tests` (CMakeLists.txt) with --xunit so catkin_test_results counts it.
"""
import pathlib
import re
import unittest

import xunit_runner  # beside this file

REPO = pathlib.Path(__file__).resolve().parents[2]
LINK = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)(?:\s+\"[^\"]*\")?\)")
FENCE = re.compile(r"^\s*(```|~~~)")


def documents():
    return [REPO / "README.md", *sorted((REPO / "docs").rglob("*.md"))]


def prose_lines(path):
    """(line number, text) of the lines outside fenced code blocks."""
    inside = False
    for number, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
        if FENCE.match(line):
            inside = not inside
            continue
        if not inside:
            yield number, line


def anchor(heading):
    """GitHub's anchor of a heading: markup removed, lower case, punctuation dropped, spaces to -."""
    text = re.sub(r"\[([^\]]*)\]\([^)]*\)", r"\1", heading.strip())
    text = text.replace("`", "").lower()
    text = re.sub(r"[^\w\- ]", "", text)
    return text.replace(" ", "-")


def anchors(path):
    seen, out = {}, set()
    for _, line in prose_lines(path):
        m = re.match(r"^#{1,6}\s+(.*?)\s*#*\s*$", line)
        if not m:
            continue
        a = anchor(m.group(1))
        n = seen.get(a, 0)
        seen[a] = n + 1
        out.add(a if n == 0 else f"{a}-{n}")
    return out


def broken_links(path):
    """'file:line: target (why)' for each relative link of path that does not resolve."""
    bad = []
    for number, line in prose_lines(path):
        for target in LINK.findall(line):
            if re.match(r"^[a-z][a-z0-9+.-]*:", target):  # http:, https:, mailto:
                continue
            file_part, _, fragment = target.partition("#")
            dest = (path.parent / file_part).resolve() if file_part else path
            where = f"{path.relative_to(REPO)}:{number}: {target}"
            if not dest.exists():
                bad.append(f"{where} (no such file {dest.relative_to(REPO) if REPO in dest.parents else dest})")
            elif fragment and dest.suffix == ".md" and fragment not in anchors(dest):
                bad.append(f"{where} (no heading with the anchor #{fragment} in {dest.relative_to(REPO)})")
    return bad


class DocLinks(unittest.TestCase):
    def test_every_relative_link_resolves(self):
        bad = [b for doc in documents() for b in broken_links(doc)]
        self.assertEqual(bad, [], "\n".join(bad))

    def test_links_are_checked_at_all(self):
        # The checker finds the README's links to docs/ (so a regex that matches nothing fails here).
        targets = [t for _, line in prose_lines(REPO / "README.md") for t in LINK.findall(line)]
        self.assertIn("docs/reliability.md", targets)

    def test_a_broken_link_is_reported(self):
        import tempfile
        with tempfile.TemporaryDirectory(dir=REPO / "docs") as d:
            doc = pathlib.Path(d) / "broken.md"
            doc.write_text("# Title\n\n[a](missing.md) [b](#title) [c](#nope) [d](../design.md#nope)\n")
            bad = broken_links(doc)
        self.assertEqual(len(bad), 3, bad)

    def test_readme_is_a_short_guide(self):
        lines = (REPO / "README.md").read_text(encoding="utf-8").count("\n")
        self.assertLessEqual(lines, 400)

    def test_no_tracker_issue_numbers_in_product_text(self):
        pattern = re.compile(r"\bissues? #?\d+", re.IGNORECASE)
        bad = [f"{doc.relative_to(REPO)}:{n}: {line.strip()}" for doc in documents()
               for n, line in enumerate(doc.read_text(encoding="utf-8").splitlines(), 1) if pattern.search(line)]
        self.assertEqual(bad, [], "\n".join(bad))


if __name__ == "__main__":
    xunit_runner.main(DocLinks, "doc_links_test")
