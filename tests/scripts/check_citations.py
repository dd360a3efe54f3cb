#!/usr/bin/python3
"""Every document the repository cites is in the repository, and every section it cites exists.

Usage: check_citations.py ROOT        check the files of ROOT (exit 1 on a finding)
       check_citations.py --self-test plant bad citations in a scratch tree and require each to
                                      be found (and a clean tree to pass)

Files: the tracked and untracked-but-not-ignored files of ROOT (`git ls-files`), or every file
below ROOT outside build*/ runs/ Testing/ .git/ when ROOT is not a git checkout; binary files are
skipped. CHANGELOG.md and docs/notes/ are history and are not checked, nor is this file (it
names what it looks for). Rules, printed as
FILE:LINE: RULE: TEXT:

  outside-note     a note kept outside the repository is named (the shared folder beside the
                   checkout, the old design and physics notes, the peer, performance and style
                   notes, the paper's text file; the patterns are in OUTSIDE)
  absolute-path    /work/... anywhere; /tmp/... in a document (*.md, docs/), except ipc:// socket
                   endpoints
  missing-doc      docs/NAME.md is cited but does not exist
  missing-section  docs/NAME.md §N (also §N.M, §N item K = §N.K, §N–§M, §N, §M)
                   cites a section number that no heading of NAME.md carries; in a markdown
                   file with numbered headings a bare §N must be one of its own
  missing-title    docs/NAME.md §N "Title": the quoted words do not occur in section N
  broken-link      a relative markdown link [text](path) that leaves ROOT or names no file
"""
import os
import pathlib
import re
import subprocess
import sys
import tempfile

EXCLUDED_FILES = {"CHANGELOG.md"}
EXCLUDED_DIRS = ("docs/notes/",)
SELF = "tests/scripts/check_citations.py"
BINARY_EXT = {".png", ".jpg", ".jpeg", ".gif", ".pdf", ".h5", ".hdf5", ".gz", ".zip", ".ico"}
WALK_SKIP = re.compile(r"^(build[^/]*|runs|Testing|\.git)$")

# Names of notes that live outside the repository (written with character classes so that a
# plain search for the names does not find this file).
OUTSIDE = re.compile(r"\.\.[/]shared|physics[-]spec|performance[-]notes|\bpeers[.]md|"
                     r"style[-]anchors|reference[/]paper/")
OUTSIDE_EXAMPLE = ".." + "/shared/DESIGN.md"  # for the self-test
WORK_PATH = re.compile(r"(?<![\w.])/work/")
TMP_PATH = re.compile(r"(?<!ipc://)(?<![\w.])/tmp/[\w.-]*")
DOC = r"docs/(?:[\w-]+/)*[\w-]+\.md"
DOC_MENTION = re.compile(r"(?<![\w/.-])(" + DOC + r")")
SECTION = r"§(\d+(?:\.\d+)*)(?:\s+item\s+(\d+))?"
SEP = r"\s*(?:,|and|or|–|-|&)?\s*"
TITLE = r"(?:\s+[\"“][^\"”\n]{1,80}[\"”])?"
REF_RUN = re.compile(r"(?<![\w/.-])(" + DOC + r")(?:'s)?\s+((?:" + SECTION + TITLE + SEP + r")+)")
ONE_SECTION = re.compile(SECTION + r"(?:\s+[\"“]([^\"”\n]{1,80})[\"”])?")
BARE_SECTION = re.compile(r"(?<![\w.])" + SECTION)
HEADING = re.compile(r"^(#{1,6})\s+(\d+(?:\.\d+)*)\.?(?=\s|$)(.*)$")
ANY_HEADING = re.compile(r"^(#{1,6})\s")
LINK = re.compile(r"\[[^\]\n]*\]\(([^)\s]+)(?:\s+\"[^\"]*\")?\)")
# Comment leaders at the start of a line, removed so that a citation may run on over a comment's
# line break (`docs/DESIGN.md §4` / `/// "Neighbours"`).
COMMENT_LEADER = re.compile(r"\n[ \t]*(?:///?|#+|\*|--)[ \t]?")
FENCE = re.compile(r"^```")


def list_files(root):
    try:
        out = subprocess.run(["git", "-C", str(root), "ls-files", "--cached", "--others",
                              "--exclude-standard", "-z"], capture_output=True, check=True)
        names = [n for n in out.stdout.decode().split("\0") if n]
        if names:
            return sorted(set(names))
    except (OSError, subprocess.CalledProcessError):
        pass
    names = []
    for dirpath, dirnames, filenames in os.walk(root):
        dirnames[:] = [d for d in dirnames if not WALK_SKIP.match(d)]
        for f in filenames:
            names.append(os.path.relpath(os.path.join(dirpath, f), root).replace(os.sep, "/"))
    return sorted(names)


def read_text(path):
    if path.suffix.lower() in BINARY_EXT or not path.is_file():
        return None
    data = path.read_bytes()
    if b"\0" in data:
        return None
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError:
        return None


class Sections:
    """Numbered headings of one markdown file: number -> the text of that section."""

    def __init__(self, text):
        self.bodies = {}
        lines = text.splitlines()
        starts = []  # (line index, level, number)
        in_fence = False
        for k, line in enumerate(lines):
            if FENCE.match(line):
                in_fence = not in_fence
            if in_fence:
                continue
            m = HEADING.match(line)
            if m:
                starts.append((k, len(m.group(1)), m.group(2)))
            elif ANY_HEADING.match(line):
                starts.append((k, len(ANY_HEADING.match(line).group(1)), None))
        for n, (k, level, number) in enumerate(starts):
            if number is None:
                continue
            end = len(lines)
            for k2, level2, _ in starts[n + 1:]:
                if level2 <= level:
                    end = k2
                    break
            self.bodies[number] = "\n".join(lines[k:end])

    def has(self, number):
        return number in self.bodies

    def contains(self, number, words):
        norm = lambda s: re.sub(r"\s+", " ", s).lower()
        return norm(words) in norm(self.bodies.get(number, ""))


def line_of(text, offset):
    return text.count("\n", 0, offset) + 1


def check_file(root, rel, text, sections_of, out):
    is_doc = rel.endswith(".md") or rel.startswith("docs/")
    is_md = rel.endswith(".md")
    raw_lines = text.splitlines()

    def report(offset, rule, what, lines_text=text):
        n = line_of(lines_text, offset)
        line = raw_lines[n - 1].strip() if 0 < n <= len(raw_lines) else ""
        out.append((rel, n, rule, f"{what} | {line[:140]}"))

    for m in OUTSIDE.finditer(text):
        report(m.start(), "outside-note", m.group(0))
    for m in WORK_PATH.finditer(text):
        report(m.start(), "absolute-path", "/work/ path")
    if is_doc:
        for m in TMP_PATH.finditer(text):
            report(m.start(), "absolute-path", m.group(0))
    for m in DOC_MENTION.finditer(text):
        if not (root / m.group(1)).is_file():
            report(m.start(), "missing-doc", m.group(1))

    # Section references, on text whose comment leaders are removed (same line count).
    flat = text if is_md else COMMENT_LEADER.sub("\n", text)
    cited_spans = []
    for m in REF_RUN.finditer(flat):
        doc = m.group(1)
        cited_spans.append((m.start(2), m.end(2)))
        target = sections_of(doc)
        if target is None:
            continue  # missing-doc already
        for s in ONE_SECTION.finditer(m.group(2)):
            number, item, title = s.group(1), s.group(2), s.group(3)
            at = m.start(2) + s.start()
            for want in [number] + ([f"{number}.{item}"] if item else []):
                if not target.has(want):
                    report(at, "missing-section", f"{doc} §{want}", flat)
            if title and target.has(number) and not target.contains(number, title):
                report(at, "missing-title", f'{doc} §{number} "{title}"', flat)
    if is_md:
        own = sections_of(rel)
        if own is not None and own.bodies:
            for s in BARE_SECTION.finditer(flat):
                if any(a <= s.start() < b for a, b in cited_spans):
                    continue
                for want in [s.group(1)] + ([f"{s.group(1)}.{s.group(2)}"] if s.group(2) else []):
                    if not own.has(want):
                        report(s.start(), "missing-section", f"{rel} §{want} (own section)")
        base = (root / rel).parent
        for m in LINK.finditer(text):
            target = m.group(1).split("#", 1)[0]
            if not target or re.match(r"^[a-z][a-z0-9+.-]*:", target) or target.startswith("/"):
                continue
            resolved = (base / target).resolve()
            inside = resolved == root.resolve() or root.resolve() in resolved.parents
            if not inside or not resolved.exists():
                report(m.start(), "broken-link", m.group(1))


def check(root):
    root = pathlib.Path(root)
    cache = {}

    def sections_of(doc):
        if doc not in cache:
            text = read_text(root / doc) if (root / doc).is_file() else None
            cache[doc] = Sections(text) if text is not None else None
        return cache[doc]

    findings = []  # (file, line, rule, text), each once
    scanned = 0
    for rel in list_files(root):
        if rel in EXCLUDED_FILES or rel.startswith(EXCLUDED_DIRS) or rel == SELF:
            continue
        text = read_text(root / rel)
        if text is None:
            continue
        scanned += 1
        found = []
        check_file(root, rel, text, sections_of, found)
        findings.extend(f for k, f in enumerate(found) if f not in found[:k])
    return scanned, findings


def main_check(root):
    scanned, findings = check(root)
    for rel, n, rule, what in findings:
        print(f"{rel}:{n}: {rule}: {what}")
    if scanned == 0:
        print(f"check_citations.py: no files under {root}", file=sys.stderr)
        return 1
    print(f"check_citations.py: {scanned} files scanned, {len(findings)} findings")
    return 1 if findings else 0


def self_test():
    """Plant each kind of bad citation in a scratch tree; each must be found, a clean tree pass."""
    good_doc = ("# Doc\n\n## 1. First\n\nSee §2.\n\n## 2. Second\n\n### 2.1 Part\n\n"
                "Words about \"Threads\" here.\n\n### 2.2 Other\n")
    clean = {
        "docs/A.md": good_doc + "\n[link](B.md) and [web](https://example.org)\n",
        "docs/B.md": "# B\n\nCites docs/A.md §1, §2.1 and §2 \"Threads\";\n"
                     "docs/A.md §2 item 2.\n"
                     "Endpoint ipc:///tmp/x.ipc is fine.\n",
        "src/code.hpp": "/// Cites docs/A.md §1–§2 and docs/A.md §2\n/// \"Threads\".\n",
        "CHANGELOG.md": "history may cite " + OUTSIDE_EXAMPLE + " and docs/GONE.md §9\n",
        "docs/notes/old.md": "a note may cite /work/shared and docs/A.md §7\n",
    }
    planted = {
        "outside-note": ("src/x.cpp", "// see " + OUTSIDE_EXAMPLE + "\n"),
        "absolute-path": ("docs/C.md", "# C\n\nRun /tmp/script.sh first.\n"),
        "missing-doc": ("src/y.cpp", "// docs/MISSING.md explains\n"),
        "missing-section": ("src/z.cpp", "// docs/A.md §3 says so\n"),
        "missing-title": ("src/t.cpp", "// docs/A.md §1 \"Threads\"\n"),
        "broken-link": ("docs/D.md", "# D\n\n[up](../../outside.md)\n"),
    }
    failures = []
    with tempfile.TemporaryDirectory() as tmp:
        root = pathlib.Path(tmp)
        for rel, body in clean.items():
            (root / rel).parent.mkdir(parents=True, exist_ok=True)
            (root / rel).write_text(body, encoding="utf-8")
        _, found = check(root)
        if found:
            failures.append(f"clean tree has findings: {found}")
        for rule, (rel, body) in planted.items():
            path = root / rel
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(body, encoding="utf-8")
            _, found = check(root)
            rules = {f[2] for f in found if f[0] == rel}
            if rule not in rules:
                failures.append(f"planted {rule} in {rel} not found (found {sorted(rules)})")
            path.unlink()
        # The work path rule covers code too, the /tmp rule documents only.
        (root / "src/w.cpp").write_text("// built in /work/main/build\n// uses /tmp/x\n")
        _, found = check(root)
        if [f[2] for f in found] != ["absolute-path"]:
            failures.append(f"/work in code must be found and /tmp in code not: {found}")
    for f in failures:
        print(f"check_citations.py --self-test: FAIL: {f}")
    print(f"check_citations.py --self-test: {len(planted) + 2} cases, {len(failures)} failures")
    return 1 if failures else 0


if __name__ == "__main__":
    if len(sys.argv) == 2 and sys.argv[1] == "--self-test":
        sys.exit(self_test())
    if len(sys.argv) != 2:
        print("usage: check_citations.py ROOT | --self-test", file=sys.stderr)
        sys.exit(2)
    sys.exit(main_check(sys.argv[1]))
