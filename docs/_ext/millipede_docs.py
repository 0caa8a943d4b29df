"""Sphinx extension of the millipede docs:

- writes the generated reference pages (docgen.py) into docs/reference/generated before
  Sphinx reads the sources;
- reads the library's docstrings, written as plain text for ``help()`` (hanging indents
  for continued lines, ``Attributes:`` headers, ``|v|`` for a norm), as reStructuredText:
  continued lines are joined, the lines under a header become a list, and a ``|`` outside
  literals is taken literally.
"""

from __future__ import annotations

import re
from pathlib import Path

import docgen


def _generate(app) -> None:
    docgen.write_all(Path(app.srcdir) / "reference" / "generated")


def _indent(line: str) -> int:
    return len(line) - len(line.lstrip())


def _escape_bars(line: str) -> str:
    parts = re.split(r"(``.*?``)", line)
    return "".join(p if p.startswith("``") else p.replace("|", "\\|") for p in parts)


def plain_to_rest(lines: list[str]) -> list[str]:
    """The docstring's lines as reStructuredText (see the module docstring)."""
    # literal blocks (after "::") and doctests are kept as they are
    out: list[str] = []
    literal_indent = None
    for line in lines:
        if literal_indent is not None:
            if line.strip() and _indent(line) <= literal_indent:
                literal_indent = None
            else:
                out.append(line)
                continue
        if line.strip().startswith(">>>") or line.strip().startswith("..."):
            out.append(line)
            continue
        prev = out[-1] if out else ""
        if (
            line.strip()
            and prev.strip()
            and _indent(line) > _indent(prev)
            and not prev.rstrip().endswith(":")
            and not prev.strip().startswith((">>>", "..", "- ", "* "))
        ):
            out[-1] = prev.rstrip() + " " + _escape_bars(line.strip())  # a continued line
            continue
        line = _escape_bars(line)
        if line.rstrip().endswith("::"):
            literal_indent = _indent(line)
        out.append(line)
    # a header line ("Attributes:") followed by indented lines: those become a list
    result: list[str] = []
    i = 0
    while i < len(out):
        line = out[i]
        result.append(line)
        nxt = out[i + 1] if i + 1 < len(out) else ""
        if (
            line.rstrip().endswith(":")
            and not line.rstrip().endswith("::")
            and nxt.strip()
            and _indent(nxt) > _indent(line)
            and not nxt.strip().startswith(">>>")
        ):
            base = _indent(line)
            result.append("")
            i += 1
            while i < len(out) and out[i].strip() and _indent(out[i]) > base:
                item = out[i].strip()
                result.append(" " * base + (item if item.startswith(("- ", "* ")) else "- " + item))
                i += 1
            result.append("")
            continue
        i += 1
    return result


def _docstring(app, what, name, obj, options, lines) -> None:
    lines[:] = plain_to_rest(lines)


def setup(app):
    app.connect("builder-inited", _generate)
    app.connect("autodoc-process-docstring", _docstring)
    return {"version": "1", "parallel_read_safe": True, "parallel_write_safe": True}
