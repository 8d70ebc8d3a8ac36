#!/usr/bin/env python3
"""fsmh — references to the repository's own documents stay true.

usage: check_doc_refs.py [--root DIR] [--no-git]
       check_doc_refs.py --self-test NAME|all

Scans every text file of the repository (git ls-files: tracked files plus new,
not ignored ones; without git or with --no-git, a walk of the tree without
build/, out/ and .git) and reports, as FILE:LINE: message, every

  * reference to a markdown file of the repository that does not exist:
    a path from the repository root whose first folder is one of the
    repository's folders (`docs/models.md`, `can_dbc/README.md`), a bare
    `README.md` (the citing file's folder or the root), another bare name
    (`deviations.md`) that no markdown file of the repository carries, or a
    markdown link target (relative to the citing file);
  * quoted section name after such a reference, `docs/models.md "Delays in
    ticks"` (also `docs/x.md, "..."` and a quote continued on the next comment
    line), that is not a heading of that document (compared case-insensitively,
    markdown backticks and runs of spaces ignored), and link anchors
    (`models.md#delays-in-ticks`) that match no heading;
  * reference outside the repository (the background folder beside it) and
    any mention of the old background documents' file names.

Paths with shell or CMake variables or placeholders ($x, ${X}, <preset>) and
paths under folders that are not the repository's (out/, build/) are outputs,
not references, and are skipped; so is `report.md`, the file fsmh-report writes.
Files under tests/docs/fixtures/ (this check's self-test inputs) and this script
are not scanned.

Exit status: 0 no finding, 1 findings, 2 usage error.

Self-test: each fixture under tests/docs/fixtures/NAME is a miniature
repository; the check must fail on it and name every FILE:LINE listed in
SELF_TESTS (or pass on the fixture `clean`). Exit 0 when it behaves so.
"""

import sys

sys.dont_write_bytecode = True  # no __pycache__ in the source tree

import argparse
import os
import re
import subprocess

FIXTURES_REL = "tests/docs/fixtures"
SELF_REL = "tests/docs/check_doc_refs.py"  # quotes patterns and fixture names; not a document of its own

# Written in pieces so that this file does not contain what it forbids.
OUTSIDE_PATTERNS = [re.compile(re.escape(".." + "/shared")), re.compile(re.escape("/work" + "/shared"))]
OLD_NAMES = ["MODEL" + "_SPEC", "JRC" + "_CUTIN", "JRC" + "_SCENARIOS", "V" + "CAN", "DE" + "SIGN"]
OLD_NAME_RE = re.compile(r"(?<![A-Za-z0-9_])(" + "|".join(OLD_NAMES) + r")\.md(?![A-Za-z0-9_])")

# Files that programs of the repository write (not documents to reference).
GENERATED_OUTPUTS = {"report.md"}  # fsmh-report: DIR/report/report.md

TOKEN_CHARS = r"A-Za-z0-9_./\-$<>{}~"
MD_TOKEN_RE = re.compile(r"(?<![" + TOKEN_CHARS + r"])([" + TOKEN_CHARS + r"]*?\.md)(?![A-Za-z0-9_])")
LINK_RE = re.compile(r"\]\(([^)\s]+)\)")
QUOTE_START_RE = re.compile(r'^(?:\s+|\s*,\s*)"')
COMMENT_LEADER_RE = re.compile(r"^\s*(?:/\*+|//+|#+|\*+|--|;+)?\s*")
HEADING_RE = re.compile(r"^(#{1,6})\s+(.*?)\s*#*\s*$")
FENCE_RE = re.compile(r"^\s*(```|~~~)")

# name -> FILE:LINE locations that the check must report on fixture NAME ([] = must pass).
SELF_TESTS = {
    "missing_document": ["src/model.cpp:3", "notes.txt:2", "docs/guide.md:5"],
    "missing_section": ["src/model.cpp:2", "src/model.cpp:4", "docs/guide.md:7"],
    "outside_reference": ["src/model.cpp:2", "scripts/run.sh:3"],
    "old_name": ["src/model.cpp:2"],
    "clean": [],
}


def normalise(text):
    return " ".join(text.replace("`", "").split()).casefold()


def slug(text):
    """GitHub's heading anchor: lower case, punctuation dropped, spaces to hyphens."""
    s = text.replace("`", "").strip().lower()
    s = re.sub(r"[^\w\- ]", "", s)
    return s.replace(" ", "-")


class Repo:
    def __init__(self, root, use_git, exclude_prefixes):
        self.root = os.path.abspath(root)
        self.used_git = False
        self.files = self._list_files(use_git, exclude_prefixes)
        self.all_files = set(self._list_files(use_git, []))
        self.top_dirs = {f.split("/", 1)[0] for f in self.all_files if "/" in f} | {"docs"}
        self.md_basenames = {f.rsplit("/", 1)[-1] for f in self.all_files if f.endswith(".md")}
        self._headings = {}

    def _list_files(self, use_git, exclude_prefixes):
        files = None
        if use_git:
            try:
                out = subprocess.run(["git", "-C", self.root, "ls-files", "-z", "--cached", "--others",
                                      "--exclude-standard"], capture_output=True, check=True).stdout
                files = [f for f in out.decode("utf-8", "surrogateescape").split("\0") if f]
                self.used_git = True
            except (OSError, subprocess.CalledProcessError):
                files = None
        if files is None:
            files = []
            for dirpath, dirnames, filenames in os.walk(self.root):
                rel_dir = os.path.relpath(dirpath, self.root)
                dirnames[:] = sorted(d for d in dirnames if not (rel_dir == "." and d in ("build", "out", ".git"))
                                     and d != "__pycache__")
                for name in sorted(filenames):
                    rel = os.path.normpath(os.path.join(rel_dir, name)).replace(os.sep, "/")
                    files.append(rel)
        files = [f for f in files if os.path.isfile(os.path.join(self.root, f))]
        return sorted(f for f in files if not any(f == p or f.startswith(p + "/") for p in exclude_prefixes))

    def exists(self, rel):
        rel = os.path.normpath(rel).replace(os.sep, "/")
        return (not rel.startswith("../")) and os.path.isfile(os.path.join(self.root, rel))

    def headings(self, rel):
        """(normalised names, anchor slugs) of a markdown file's headings."""
        if rel not in self._headings:
            names, slugs, seen = set(), set(), {}
            in_fence = False
            text = read_text(os.path.join(self.root, rel)) or ""
            for line in text.splitlines():
                if FENCE_RE.match(line):
                    in_fence = not in_fence
                    continue
                m = None if in_fence else HEADING_RE.match(line)
                if m:
                    names.add(normalise(m.group(2)))
                    base = slug(m.group(2))
                    n = seen.get(base, 0)
                    slugs.add(base if n == 0 else "%s-%d" % (base, n))
                    seen[base] = n + 1
            self._headings[rel] = (names, slugs)
        return self._headings[rel]


def read_text(path):
    try:
        with open(path, "rb") as f:
            data = f.read()
    except OSError:
        return None
    if b"\0" in data[:8192]:
        return None
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError:
        return None


def quoted_after(lines, index, rest):
    """The quoted name right after a reference (None if there is none, "" if unterminated)."""
    m = QUOTE_START_RE.match(rest)
    if not m:
        return None
    text = rest[m.end():]
    for extra in range(3):
        end = text.find('"')
        if end >= 0:
            return text[:end]
        nxt = index + 1 + extra
        if nxt >= len(lines):
            break
        text += " " + COMMENT_LEADER_RE.sub("", lines[nxt], count=1)
    return ""


def check_file(repo, rel, findings):
    text = read_text(os.path.join(repo.root, rel))
    if text is None:
        return 0
    here = os.path.dirname(rel)
    lines = text.splitlines()
    count = 0

    def report(line_no, message):
        findings.append("%s:%d: %s" % (rel, line_no, message))

    def check_section(line_no, targets, name, shown):
        for t in targets:
            if normalise(name) in repo.headings(t)[0]:
                return
        report(line_no, '%s "%s": no such heading in %s' % (shown, name, " or ".join(targets)))

    for i, line in enumerate(lines):
        n = i + 1
        for pat in OUTSIDE_PATTERNS:
            for m in pat.finditer(line):
                report(n, "'%s': a reference outside the repository (cite the document in docs/ instead)"
                       % m.group(0))
        for m in OLD_NAME_RE.finditer(line):
            report(n, "'%s': an old background document's name (its content is in docs/)" % m.group(0))

        link_spans = []
        for m in LINK_RE.finditer(line):
            link_spans.append(m.span(1))
            target = m.group(1)
            if "://" in target or target.startswith("mailto:"):
                continue
            path, _, anchor = target.partition("#")
            if path and not path.endswith(".md"):
                continue
            count += 1
            resolved = rel if not path else os.path.normpath(os.path.join(here, path)).replace(os.sep, "/")
            if path and not repo.exists(resolved):
                report(n, "link to '%s': no such file (resolved from %s/)" % (path, here or "."))
                continue
            if anchor and resolved.endswith(".md") and anchor not in repo.headings(resolved)[1]:
                report(n, "link anchor '#%s': no such heading in %s" % (anchor, resolved))

        for m in MD_TOKEN_RE.finditer(line):
            if any(a <= m.start(1) < b for a, b in link_spans):
                continue
            token = m.group(1)
            if OLD_NAME_RE.search(token):
                continue  # reported above
            if token.rsplit("/", 1)[-1] == ".md":
                continue  # a file-name suffix in code, not a name
            if any(c in token for c in "$<>{}~") or token.startswith("/"):
                continue  # a variable, a placeholder or an absolute path: not a repository reference
            if "/" in token:
                first = token.split("/", 1)[0]
                if first in repo.top_dirs:
                    targets = [os.path.normpath(token).replace(os.sep, "/")]
                    count += 1
                    if not repo.exists(targets[0]):
                        report(n, "'%s': no such file in the repository" % token)
                        continue
                else:
                    local = os.path.normpath(os.path.join(here, token)).replace(os.sep, "/")
                    if not repo.exists(local):
                        continue  # an output path (out/, build/, DIR/...), not a reference
                    targets = [local]
                    count += 1
            else:
                if token in GENERATED_OUTPUTS:
                    continue
                count += 1
                targets = []
                for t in ((here + "/" + token) if here else token, token):  # the citing file's folder, the root
                    if repo.exists(t) and t not in targets:
                        targets.append(t)
                if not targets:
                    if token in repo.md_basenames:
                        continue  # names a document elsewhere in the repository (a folder's own file list)
                    report(n, "'%s': no markdown file of that name in the repository" % token)
                    continue
            name = quoted_after(lines, i, line[m.end(1):])
            if name is None:
                continue
            if name == "":
                report(n, "'%s': quoted section name is not closed within three lines" % token)
                continue
            check_section(n, targets, name, token)
    return count


def run(root, use_git, exclude_prefixes):
    repo = Repo(root, use_git, exclude_prefixes)
    findings = []
    refs = 0
    for rel in repo.files:
        refs += check_file(repo, rel, findings)
    return repo, findings, refs


def self_test(names, script_dir):
    fixtures = os.path.join(script_dir, "fixtures")
    ok = True
    for name in names:
        expected = SELF_TESTS[name]
        repo, findings, refs = run(os.path.join(fixtures, name), False, [])
        for f in findings:
            print("  %s: %s" % (name, f))
        if not expected:
            good = not findings and refs > 0
            print("self-test %s: %s (%d findings, %d references; expected none)"
                  % (name, "ok" if good else "FAILED", len(findings), refs))
        else:
            missing = [loc for loc in expected if not any(f.startswith(loc + ":") for f in findings)]
            extra = [f for f in findings if not any(f.startswith(loc + ":") for loc in expected)]
            good = bool(findings) and not missing and not extra
            print("self-test %s: %s (%d findings; expected at %s%s%s)"
                  % (name, "ok, the check fails as it must" if good else "FAILED", len(findings), ", ".join(expected),
                     "; missing " + ", ".join(missing) if missing else "",
                     "; unexpected " + "; ".join(extra) if extra else ""))
        ok = ok and good
    return 0 if ok else 1


def main():
    script_dir = os.path.dirname(os.path.abspath(__file__))
    ap = argparse.ArgumentParser(description="Check references to the repository's markdown documents.")
    ap.add_argument("--root", default=os.path.normpath(os.path.join(script_dir, "..", "..")))
    ap.add_argument("--no-git", action="store_true", help="walk the tree instead of asking git for the file list")
    ap.add_argument("--self-test", metavar="NAME", help="run the check on a fixture (%s, or all)"
                    % ", ".join(SELF_TESTS))
    try:
        a = ap.parse_args()
    except SystemExit as e:
        return 2 if e.code else 0
    if a.self_test:
        names = list(SELF_TESTS) if a.self_test == "all" else [a.self_test]
        if any(nm not in SELF_TESTS for nm in names):
            print("check_doc_refs: unknown self-test '%s' (%s, all)" % (a.self_test, ", ".join(SELF_TESTS)),
                  file=sys.stderr)
            return 2
        return self_test(names, script_dir)
    if not os.path.isdir(a.root):
        print("check_doc_refs: --root '%s' is not a directory" % a.root, file=sys.stderr)
        return 2
    repo, findings, refs = run(a.root, not a.no_git, [FIXTURES_REL, SELF_REL])
    for f in findings:
        print(f)
    print("check_doc_refs: %d files (%s), %d references to markdown documents, %d findings"
          % (len(repo.files), "git ls-files" if repo.used_git else "tree walk", refs, len(findings)))
    return 1 if findings else 0


if __name__ == "__main__":
    sys.exit(main())
