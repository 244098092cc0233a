#!/usr/bin/env python3
"""mdBook preprocessor: LaTeX formulas to MathML at build time (no script, no network at view time).

Recognised outside code blocks and code spans:

* display: ``$$ … $$`` (may span lines) and ``\\\\[ … \\\\]``
* inline:  ``\\\\( … \\\\)`` (the form the chapters use) and ``\\( … \\)``

The chapters were written for MathJax behind Markdown's backslash escapes, in two styles:
raw LaTeX (``\\alpha``, ``\\\\`` or ``\\\\\\\\`` for a new row) and doubled (``\\\\alpha``).
A formula with a doubled command (two backslashes before a letter) is read in the doubled
style (CommonMark's backslash escapes undone); any other formula is raw LaTeX, except that
``\\\\\\\\`` is a new row. Every formula is converted with ``latex2mathml``; a formula that
fails to convert, or converts with an unknown command left in it, fails the build with the
chapter, line and formula.

Run by mdBook (``[preprocessor.math]`` in book.toml); ``python3 mathml.py check FILE.md …``
converts the formulas of the given files and reports every failure (no mdBook needed).
"""

from __future__ import annotations

import html
import json
import re
import sys

try:
    from latex2mathml.converter import convert as _latex_to_mathml
except ImportError:  # pragma: no cover - reported to the user
    sys.stderr.write(
        "math preprocessor: the Python package latex2mathml is missing; install it with\n"
        "  pip install latex2mathml==3.81.1\n"
        "(.ci/run installs it into the same venv as mdBook and puts that venv on PATH)\n"
    )
    sys.exit(1)


class MathError(Exception):
    """A formula that does not convert (or a delimiter that is not closed)."""


# CommonMark: a backslash before ASCII punctuation escapes it
_PUNCT = set("!\"#$%&'()*+,-./:;<=>?@[\\]^_`{|}~")
_DOUBLED_COMMAND = re.compile(r"(?<!\\)\\\\[A-Za-z]")
# commands latex2mathml does not know, in terms it does
_MACROS = {"\\arg": "\\operatorname{arg}"}
_ALIGNED = re.compile(r"\\begin\{aligned\}(.*?)\\end\{aligned\}", re.S)


def _unescape_commonmark(text: str) -> str:
    out = []
    i = 0
    while i < len(text):
        c = text[i]
        if c == "\\" and i + 1 < len(text) and text[i + 1] in _PUNCT:
            out.append(text[i + 1])
            i += 2
        else:
            out.append(c)
            i += 1
    return "".join(out)


def source_to_latex(src: str) -> str:
    """The LaTeX a formula's source text means (see the module doc for the two styles)."""
    if _DOUBLED_COMMAND.search(src):
        latex = _unescape_commonmark(src)
    else:
        latex = src.replace("\\\\\\\\", "\\\\")
    for command, replacement in _MACROS.items():
        latex = re.sub(re.escape(command) + r"(?![A-Za-z])", lambda _: replacement, latex)
    return _ALIGNED.sub(_aligned_to_array, latex)


def _aligned_to_array(m: re.Match) -> str:
    # latex2mathml prints `&` of `aligned` literally; an array with right/left columns is
    # the same layout
    body = m.group(1)
    cols = max(row.count("&") for row in body.split("\\\\")) + 1
    spec = ("rl" * cols)[:cols]
    return "\\begin{array}{" + spec + "}" + body + "\\end{array}"


_TEXT = re.compile(r">([^<]+)<")
# characters that Markdown would read inside inline HTML text (emphasis, escapes, links,
# table cells, code spans, strikethrough)
_MD_SPECIAL = {c: "&#%d;" % ord(c) for c in "*_\\`[]|~$#!"}
_MD_SPECIAL.update({"&": "&amp;", "<": "&lt;", ">": "&gt;"})


def _protect(text: str) -> str:
    return "".join(_MD_SPECIAL.get(c, c) for c in html.unescape(text))


def to_mathml(latex: str, display: bool) -> str:
    """MathML for one formula; raises MathError when it does not convert cleanly."""
    try:
        mathml = _latex_to_mathml(latex, display="block" if display else "inline")
    except Exception as err:  # latex2mathml raises many kinds
        raise MathError(f"{type(err).__name__}: {err}") from None
    for text in _TEXT.findall(mathml):
        plain = html.unescape(text)
        if "\\" in plain:
            raise MathError(f"unknown command left in the output: {plain.strip()!r}")
        if plain.strip() == "&":
            raise MathError("an alignment `&` outside a matrix or array")
    if "merror" in mathml:
        raise MathError("latex2mathml reported an error")
    mathml = mathml.replace(' xmlns="http://www.w3.org/1998/Math/MathML"', "")
    mathml = _table_lines_as_borders(mathml)
    mathml = _TEXT.sub(lambda m: ">" + _protect(m.group(1)) + "<", mathml)
    if display:
        return '<span class="math-display">' + mathml + "</span>"
    return mathml


_TAG = re.compile(r"<(/?)(mtable|mtr|mtd)\b([^>]*)>")
_LINES = re.compile(r'(columnlines|rowlines)="([^"]*)"')


def _table_lines_as_borders(mathml: str) -> str:
    """`columnlines`/`rowlines` (the `|` and `\\hline` of an array) as cell borders.

    MathML Core, which browsers implement, dropped these attributes; a border on the cells
    draws the same lines.
    """
    out: list[str] = []
    stack: list[dict] = []
    last = 0
    for m in _TAG.finditer(mathml):
        out.append(mathml[last : m.start()])
        last = m.end()
        closing, tag, attrs = m.group(1), m.group(2), m.group(3)
        if tag == "mtable":
            if closing:
                stack.pop() if stack else None
            else:
                lines = dict(_LINES.findall(attrs))
                stack.append({"cols": lines.get("columnlines", "").split(),
                              "rows": lines.get("rowlines", "").split(), "row": -1, "col": 0})
            out.append(m.group(0))
            continue
        if not stack or closing:
            out.append(m.group(0))
            continue
        table = stack[-1]
        if tag == "mtr":
            table["row"] += 1
            table["col"] = 0
            out.append(m.group(0))
            continue
        style = []
        col, row = table["col"], table["row"]
        if col < len(table["cols"]) and table["cols"][col] in ("solid", "dashed"):
            style.append("border-right:1px %s currentcolor" % table["cols"][col])
        if 0 <= row < len(table["rows"]) and table["rows"][row] in ("solid", "dashed"):
            style.append("border-bottom:1px %s currentcolor" % table["rows"][row])
        table["col"] += 1
        if style:
            out.append("<mtd%s style=\"%s\">" % (attrs, ";".join(style)))
        else:
            out.append(m.group(0))
    out.append(mathml[last:])
    return "".join(out)


_FENCE = re.compile(r"^\s*(```|~~~)")
_OPENERS = [("$$", "$$", True), ("\\\\[", "\\\\]", True), ("\\\\(", "\\\\)", False),
            ("\\(", "\\)", False)]
# a single-dollar formula written by mistake (`$x\alpha$`): the book does not use `$…$`
_STRAY_DOLLAR = re.compile(r"(?<![$\\])\$(?!\$)[^$\n]*\\[A-Za-z]+[^$\n]*(?<!\\)\$(?!\$)")


def convert_markdown(content: str, where: str) -> tuple[str, int, list[str]]:
    """Replace every formula of a chapter; returns (text, number converted, errors)."""
    out: list[str] = []
    errors: list[str] = []
    count = 0
    i = 0
    n = len(content)
    line = 1
    in_fence = False
    at_line_start = True
    while i < n:
        if at_line_start:
            end = content.find("\n", i)
            end = n if end < 0 else end + 1
            if _FENCE.match(content[i:end]):
                in_fence = not in_fence
                out.append(content[i:end])
                i, line = end, line + 1
                continue
            if in_fence:
                out.append(content[i:end])
                i, line = end, line + 1
                continue
            at_line_start = False
        c = content[i]
        if c == "\n":
            out.append(c)
            i += 1
            line += 1
            at_line_start = True
            continue
        if c == "`":
            run = len(content[i:]) - len(content[i:].lstrip("`"))
            ticks = "`" * run
            close = content.find(ticks, i + run)
            if close < 0:
                out.append(ticks)
                i += run
                continue
            span = content[i : close + run]
            out.append(span)
            line += span.count("\n")
            i = close + run
            continue
        for opener, closer, display in _OPENERS:
            if content.startswith(opener, i):
                close = content.find(closer, i + len(opener))
                # an inline formula stays inside its paragraph
                limit = content.find("\n\n", i)
                if close < 0 or (not display and 0 <= limit < close):
                    errors.append(f"{where}:{line}: {opener} is not closed by {closer}")
                    out.append(opener)
                    i += len(opener)
                    break
                src = content[i + len(opener) : close]
                try:
                    latex = source_to_latex(src)
                    mathml = to_mathml(" ".join(latex.split()), display)
                    out.append(mathml)
                    count += 1
                except MathError as err:
                    errors.append(f"{where}:{line}: {err}\n    formula: {src.strip()}")
                    out.append(content[i : close + len(closer)])
                line += src.count("\n")
                i = close + len(closer)
                break
        else:
            if c == "$":
                m = _STRAY_DOLLAR.match(content, i)
                if m and "\n" not in m.group(0):
                    errors.append(
                        f"{where}:{line}: single-dollar formula {m.group(0)!r}: "
                        "write \\\\( … \\\\) (inline) or $$ … $$ (display)"
                    )
            out.append(c)
            i += 1
    return "".join(out), count, errors


def _chapters(items):
    for item in items:
        chapter = item.get("Chapter") if isinstance(item, dict) else None
        if chapter is None:
            continue
        yield chapter
        yield from _chapters(chapter.get("sub_items", []))


def run_preprocessor() -> int:
    context, book = json.load(sys.stdin)
    items = book.get("items", book.get("sections", []))
    all_errors: list[str] = []
    for chapter in _chapters(items):
        where = chapter.get("source_path") or chapter.get("path") or chapter.get("name")
        text, _, errors = convert_markdown(chapter["content"], f"book/src/{where}")
        chapter["content"] = text
        all_errors.extend(errors)
    if all_errors:
        sys.stderr.write("math preprocessor: formulas that do not convert:\n")
        for e in all_errors:
            sys.stderr.write(e + "\n")
        return 1
    json.dump(book, sys.stdout)
    return 0


def check_files(paths: list[str]) -> int:
    total, failed = 0, 0
    for path in paths:
        with open(path, encoding="utf-8") as f:
            _, count, errors = convert_markdown(f.read(), path)
        total += count
        failed += len(errors)
        for e in errors:
            print(e)
    print(f"{total} formulas converted, {failed} failed")
    return 1 if failed else 0


def main(argv: list[str]) -> int:
    if len(argv) > 1 and argv[1] == "supports":
        return 0 if argv[2] == "html" else 1
    if len(argv) > 1 and argv[1] == "check":
        return check_files(argv[2:])
    return run_preprocessor()


if __name__ == "__main__":
    sys.exit(main(sys.argv))
