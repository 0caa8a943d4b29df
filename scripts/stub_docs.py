"""Writes the docstrings of the compiled module's World, Millipede and Recorder members (and
those of the other classes' members that have one) into python/millipede/_core.pyi, so that
IDE hovers say what help() says. The signatures stay as written in the stub; a member
missing from the stub is reported. tests/python/test_stubs.py checks that the two agree.

    .venv/bin/python scripts/stub_docs.py          # rewrite the stub
    .venv/bin/python scripts/stub_docs.py --check  # exit 1 if it would change
"""

from __future__ import annotations

import ast
import inspect
import sys
from pathlib import Path

import millipede as mp  # noqa: F401  (installs the Python-side methods: to_spec, save...)
from millipede import _core

STUB = Path(_core.__file__).with_name("_core.pyi")
CLASSES = [
    "World",
    "Millipede",
    "Recorder",
    "Perception",
    "BrainControl",
    "CommandMode",
    "Food",
    "Event",
    "Energy",
    "Profile",
    "Memory",
    "Box",
    "Sphere",
    "Cylinder",
    "Mesh",
]


def runtime_doc(cls, name: str) -> str | None:
    """The member's docstring as help() shows it, without pybind11's signature line."""
    member = inspect.getattr_static(cls, name, None)
    if member is None:
        return None
    if isinstance(member, staticmethod):
        member = member.__func__
    doc = getattr(member, "__doc__", None)
    if not doc:
        return None
    doc = inspect.cleandoc(doc)
    first, _, rest = doc.partition("\n")
    if first.startswith(f"{name}(") and ")" in first:  # pybind11's signature line
        doc = rest.strip()
    if doc.startswith("Overloaded function."):
        return None
    return doc or None


def literal(doc: str, indent: str) -> str:
    doc = doc.replace("\\", "\\\\").replace('"""', '\\"\\"\\"')
    lines = doc.split("\n")
    body = lines[0] + "".join("\n" + (indent + line if line.strip() else "") for line in lines[1:])
    if len(lines) > 1:
        body += "\n" + indent
    return f'"""{body}"""'


def rewrite(text: str) -> tuple[str, list[str]]:
    tree = ast.parse(text)
    lines = text.split("\n")
    edits = []  # (line0, col0, line1, col1, new text)
    missing = []
    for node in tree.body:
        if not (isinstance(node, ast.ClassDef) and node.name in CLASSES):
            continue
        cls = getattr(_core, node.name)
        in_stub = set()
        for f in node.body:
            if not isinstance(f, ast.FunctionDef):
                if isinstance(f, ast.AnnAssign):
                    in_stub.add(f.target.id)
                continue
            in_stub.add(f.name)
            if any(isinstance(d, ast.Attribute) and d.attr == "setter" for d in f.decorator_list):
                continue
            if f.name.startswith("_") and f.name != "__init__":
                continue
            doc = runtime_doc(cls, f.name)
            if doc is None:
                continue
            first = f.body[0]
            indent = " " * (f.col_offset + 4)
            new = literal(doc, indent)
            if (
                first.lineno == f.body[0].end_lineno
                and first.lineno == (f.end_lineno or first.lineno)
                and lines[first.lineno - 1][: first.col_offset].rstrip().endswith(":")
                and isinstance(first, ast.Expr)
                and isinstance(first.value, ast.Constant)
                and first.value.value is Ellipsis
            ):
                # `def f(...) -> T: ...` -> the docstring on its own line
                new = "\n" + indent + new
                line = lines[first.lineno - 1]
                head = line[: first.col_offset].rstrip()
                edits.append((first.lineno, len(head), first.end_lineno, first.end_col_offset, new))
            else:
                edits.append((first.lineno, first.col_offset, first.end_lineno, first.end_col_offset, new))
        public = {name for name, _ in inspect.getmembers(cls) if not name.startswith("_")}
        missing += [f"{node.name}.{name}" for name in sorted(public - in_stub)]
    for l0, c0, l1, c1, new in sorted(edits, reverse=True):
        start = lines[l0 - 1][:c0]
        end = lines[l1 - 1][c1:]
        lines[l0 - 1 : l1] = (start + new + end).split("\n")
    return "\n".join(lines), missing


def main() -> int:
    text = STUB.read_text()
    new, missing = rewrite(text)
    for name in missing:
        print(f"not in the stub: {name}", file=sys.stderr)
    if "--check" in sys.argv:
        return int(new != text or bool(missing))
    STUB.write_text(new)
    print(f"wrote {STUB}")
    return int(bool(missing))


if __name__ == "__main__":
    sys.exit(main())
