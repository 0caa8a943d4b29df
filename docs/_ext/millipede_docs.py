"""Sphinx extension of the millipede docs:

- writes the generated reference pages (docgen.py) into docs/reference/generated before
  Sphinx reads the sources;
- reads the library's docstrings, written as plain text for ``help()`` (hanging indents
  for continued lines, ``Attributes:`` headers, ``|v|`` for a norm), as reStructuredText:
  continued lines are joined, the lines under a header become a list, and a ``|`` outside
  literals is taken literally.
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

import docgen

_STUB = Path(__file__).resolve().parents[2] / "python" / "millipede" / "_core.pyi"
_SIGNATURES: dict[str, tuple[str, str | None]] | None = None


def _stub_signatures() -> dict[str, tuple[str, str | None]]:
    """{"World.add_millipede": ("(self, params: ... = None, ...)", "Millipede"), ...} from the
    compiled module's stubs (python/millipede/_core.pyi), whose types are the ones users
    write (pybind11's own signatures say ``object``)."""
    global _SIGNATURES
    if _SIGNATURES is None:
        _SIGNATURES = {}
        tree = ast.parse(_STUB.read_text())

        def visit(body, prefix):
            for node in body:
                if isinstance(node, ast.ClassDef):
                    visit(node.body, f"{prefix}{node.name}.")
                elif isinstance(node, ast.FunctionDef):
                    if any(isinstance(d, ast.Name) and d.id in ("property", "overload") for d in node.decorator_list):
                        continue
                    args = ast.unparse(node.args)
                    ret = ast.unparse(node.returns) if node.returns is not None else None
                    key = f"{prefix}{node.name}"
                    if node.name == "__init__":
                        key = prefix.rstrip(".")
                        args = re.sub(r"^self,?\s*", "", args)
                        ret = None
                    _SIGNATURES[key] = (f"({args})", ret)

        visit(tree.body, "")
    return _SIGNATURES


def _signature(app, what, name, obj, options, signature, return_annotation):
    """The stub's signature for what the compiled module defines (millipede.World.run, ...)."""
    module = getattr(obj, "__module__", None) or getattr(getattr(obj, "__objclass__", None), "__module__", None)
    qualname = getattr(obj, "__qualname__", "")
    if module != "millipede._core" and "pybind11" not in type(obj).__name__ and not qualname.startswith("PyCapsule"):
        if not (
            what in ("method", "function", "class")
            and name.startswith("millipede.")
            and signature
            and "object" in signature
        ):
            return None
    if what == "class":  # autodoc formats a class's signature itself, from __init__'s
        return None
    key = name.split(".", 1)[1] if name.startswith("millipede.") else name
    found = _stub_signatures().get(key)
    if found is None:
        return None
    return found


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
    app.connect("autodoc-process-signature", _signature)
    return {"version": "1", "parallel_read_safe": True, "parallel_write_safe": True}
