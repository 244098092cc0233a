#!/usr/bin/env python3
"""Checks over the built book (book/book), no network.

1. Links: every relative `href`/`src` of every page points to a file of the build, and
   every `#fragment` to an `id` on the target page. External links (http:, https:,
   mailto:) are listed, not fetched.
2. Math: no formula was left unconverted (`$$`, `\\(`, `\\[` in page text outside code).
3. Examples: prints the workspace examples the chapters include with {{#include}}, one
   `crate example` pair per line (`--examples`), so that `.ci/run` can run each one.

Usage: check_book.py BUILD_DIR           (links and math; exit 1 on any failure)
       check_book.py --examples SRC_DIR  (the included examples)
"""

from __future__ import annotations

import os
import re
import sys
from html.parser import HTMLParser
from urllib.parse import unquote, urlsplit


class _Page(HTMLParser):
    def __init__(self) -> None:
        super().__init__(convert_charrefs=True)
        self.ids: set[str] = set()
        self.links: list[tuple[str, int]] = []
        self.text: list[tuple[str, int]] = []
        self._code = 0
        self._skip = 0

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        for key in ("id", "name"):
            if a.get(key):
                self.ids.add(a[key])
        for key in ("href", "src"):
            if a.get(key) is not None:
                self.links.append((a[key], self.getpos()[0]))
        if tag in ("code", "pre"):
            self._code += 1
        if tag in ("script", "style"):
            self._skip += 1

    def handle_endtag(self, tag):
        if tag in ("code", "pre") and self._code:
            self._code -= 1
        if tag in ("script", "style") and self._skip:
            self._skip -= 1

    def handle_data(self, data):
        if not self._code and not self._skip:
            self.text.append((data, self.getpos()[0]))


_LEFTOVER_MATH = re.compile(r"\$\$|\\\(|\\\[")
_EXTERNAL = ("http:", "https:", "mailto:", "data:", "javascript:")
# files mdBook writes itself; not chapters
_GENERATED = {"print.html", "toc.html", "404.html"}


def check_build(root: str) -> int:
    pages: dict[str, _Page] = {}
    for dirpath, _, files in os.walk(root):
        for name in files:
            if name.endswith(".html"):
                path = os.path.normpath(os.path.join(dirpath, name))
                page = _Page()
                with open(path, encoding="utf-8") as f:
                    page.feed(f.read())
                pages[path] = page
    failures: list[str] = []
    external: set[str] = set()
    checked = 0
    for path, page in sorted(pages.items()):
        rel_page = os.path.relpath(path, root)
        for link, line in page.links:
            if link.startswith(_EXTERNAL) or link.startswith("//"):
                external.add(link)
                continue
            parts = urlsplit(link)
            target = path
            if parts.path:
                base = root if parts.path.startswith("/") else os.path.dirname(path)
                target = os.path.normpath(os.path.join(base, unquote(parts.path).lstrip("/")))
                if os.path.isdir(target):
                    target = os.path.join(target, "index.html")
                if not os.path.exists(target):
                    failures.append(f"{rel_page}:{line}: broken link {link!r}")
                    continue
            checked += 1
            if parts.fragment and target.endswith(".html"):
                ids = pages[target].ids if target in pages else set()
                if unquote(parts.fragment) not in ids:
                    failures.append(f"{rel_page}:{line}: no anchor #{parts.fragment} in "
                                    f"{os.path.relpath(target, root)}")
        if os.path.basename(path) in _GENERATED:
            continue
        for data, line in page.text:
            m = _LEFTOVER_MATH.search(data)
            if m:
                failures.append(f"{rel_page}:{line}: unconverted formula near "
                                f"{data[max(0, m.start() - 30):m.end() + 30]!r}")
    for f in failures:
        print(f)
    print(f"book check: {len(pages)} pages, {checked} internal links checked, "
          f"{len(external)} external links not fetched, {len(failures)} failures")
    return 1 if failures else 0


_INCLUDE = re.compile(r"\{\{#(?:rustdoc_)?include\s+([^}\s]+)\s*\}\}")


def included_examples(src: str) -> int:
    """Print `crate example` for each `<crate>/examples/<name>.rs` the chapters include."""
    seen: set[tuple[str, str]] = set()
    for dirpath, _, files in os.walk(src):
        for name in sorted(files):
            if not name.endswith(".md"):
                continue
            chapter = os.path.join(dirpath, name)
            with open(chapter, encoding="utf-8") as f:
                for target in _INCLUDE.findall(f.read()):
                    path = os.path.normpath(os.path.join(dirpath, target.split(":")[0]))
                    parts = path.split(os.sep)
                    if "examples" in parts and path.endswith(".rs"):
                        k = parts.index("examples")
                        crate_dir = os.sep.join(parts[:k])
                        crate = _crate_name(os.path.join(crate_dir, "Cargo.toml"))
                        seen.add((crate, os.path.splitext(parts[k + 1])[0]))
    for crate, example in sorted(seen):
        print(crate, example)
    return 0


def _crate_name(manifest: str) -> str:
    with open(manifest, encoding="utf-8") as f:
        m = re.search(r'^name\s*=\s*"([^"]+)"', f.read(), re.M)
    if not m:
        raise SystemExit(f"no package name in {manifest}")
    return m.group(1)


def main(argv: list[str]) -> int:
    if len(argv) == 3 and argv[1] == "--examples":
        return included_examples(argv[2])
    if len(argv) == 2:
        return check_build(argv[1])
    sys.stderr.write(__doc__)
    return 2


if __name__ == "__main__":
    sys.exit(main(sys.argv))
