#!/usr/bin/env python3
"""The shape of the C++ sources: each function's length and each file's, and the
includes between the layers of cpp/src (design.md, "Layers").

    python scripts/code_shape.py [--top N] [ROOT]

prints the N longest functions (lines from the signature's line to the closing brace)
and the longest files. tests/python/test_code_shape.py holds the limits.
"""

from __future__ import annotations

import argparse
import re
import sys
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SOURCE_DIRS = ("cpp/src", "cpp/include", "bindings/python")
_KEYWORDS_NOT_FUNCTIONS = ("namespace", "struct", "class", "enum", "union", "extern")
_CONTROL = {"if", "for", "while", "switch", "catch", "return", "sizeof", "decltype", "alignof"}


@dataclass
class Function:
    path: str
    name: str
    first: int  # 1-based line of the signature's start
    last: int  # 1-based line of the closing brace

    @property
    def lines(self) -> int:
        return self.last - self.first + 1


def _strip(text: str) -> str:
    """The text with comments, string and character literals blanked (newlines kept)."""
    out = []
    i, n = 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            out.append(" " * (j - i))
            i = j
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        elif c == "R" and text.startswith('R"', i):
            m = re.match(r'R"([^(]*)\(', text[i:])
            if m:
                end = text.find(")" + m.group(1) + '"', i)
                end = n if end < 0 else end + len(m.group(1)) + 2
                out.append(re.sub(r"[^\n]", " ", text[i:end]))
                i = end
            else:
                out.append(c)
                i += 1
        elif c in "\"'":
            j = i + 1
            while j < n and text[j] != c:
                j += 2 if text[j] == "\\" else 1
            j = min(j + 1, n)
            out.append(c + " " * (j - i - 2) + c if j - i >= 2 else c)
            i = j
        else:
            out.append(c)
            i += 1
    return "".join(out)


def _no_directives(text: str) -> str:
    """The text with preprocessor lines (and their continuations) blanked."""
    out, cont = [], False
    for line in text.split("\n"):
        if cont or line.lstrip().startswith("#"):
            cont = line.endswith("\\")
            out.append("")
        else:
            out.append(line)
    return "\n".join(out)


def functions(path: Path, rel: str) -> list[Function]:
    text = _no_directives(_strip(path.read_text()))
    found: list[Function] = []
    # a stack of open braces: (kind, start line, name); kind 'f' a function body, 'c' a
    # class/namespace scope in which functions may open, 'b' anything else
    stack: list[tuple[str, int, str]] = []
    head_start = 0  # where the text before the next brace began
    line_of = [0]
    for ch in text:
        line_of.append(line_of[-1] + (ch == "\n"))
    for i, ch in enumerate(text):
        if ch in ";":
            if not stack or stack[-1][0] == "c":
                head_start = i + 1
        elif ch == "{":
            head = text[head_start:i]
            kind = "b"
            name = ""
            in_function = any(k == "f" for k, _, _ in stack)
            if not in_function:
                flat = " ".join(head.split())
                flat = re.sub(r"^\s*(public|private|protected)\s*:", "", flat).strip()
                if (
                    re.match(rf"^(template\s*<.*>\s*)?({'|'.join(_KEYWORDS_NOT_FUNCTIONS)})\b", flat)
                    or flat.endswith("=")
                    or not flat
                ):
                    kind = "c"
                else:
                    m = re.search(r"([~\w:]+(?:operator\s*\S+)?)\s*\(", flat)
                    if m and m.group(1).split("::")[-1] not in _CONTROL and ")" in flat:
                        kind = "f"
                        name = m.group(1)
                    else:
                        kind = "c" if not stack or stack[-1][0] == "c" else "b"
            # the signature's first non-blank line
            first_char = head_start + (len(head) - len(head.lstrip()))
            stack.append((kind, line_of[first_char] + 1, name))
            head_start = i + 1
        elif ch == "}":
            if stack:
                kind, first, name = stack.pop()
                if kind == "f":
                    found.append(Function(rel, name, first, line_of[i] + 1))
            if not stack or stack[-1][0] == "c":
                head_start = i + 1
    return found


def sources(root: Path) -> list[Path]:
    out = []
    for d in SOURCE_DIRS:
        out += sorted(p for p in (root / d).rglob("*") if p.suffix in (".cpp", ".hpp", ".h", ".in"))
    return out


def all_functions(root: Path = ROOT) -> list[Function]:
    out = []
    for p in sources(root):
        out += functions(p, str(p.relative_to(root)))
    return sorted(out, key=lambda f: -f.lines)


def file_lengths(root: Path = ROOT) -> list[tuple[str, int]]:
    return sorted(
        ((str(p.relative_to(root)), len(p.read_text().splitlines())) for p in sources(root)), key=lambda t: -t[1]
    )


def includes(root: Path = ROOT) -> dict[str, list[str]]:
    """Each file under cpp/src (relative to cpp/src) and the project headers it includes,
    resolved relative to cpp/src where they resolve."""
    src = root / "cpp" / "src"
    out = {}
    for p in sorted(src.rglob("*")):
        if p.suffix not in (".cpp", ".hpp"):
            continue
        found = []
        for m in re.finditer(r'^\s*#\s*include\s+"([^"]+)"', p.read_text(), re.M):
            inc = m.group(1)
            for base in (p.parent, src):
                if (base / inc).exists():
                    found.append(str((base / inc).resolve().relative_to(src.resolve())))
                    break
            else:
                found.append(inc)
        out[str(p.relative_to(src))] = found
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--top", type=int, default=10)
    ap.add_argument("root", nargs="?", default=str(ROOT))
    a = ap.parse_args(argv)
    root = Path(a.root)
    print("longest functions (lines):")
    for f in all_functions(root)[: a.top]:
        print(f"  {f.lines:5d}  {f.path}:{f.first}  {f.name}")
    print("longest files (lines):")
    for path, n in file_lengths(root)[: a.top]:
        print(f"  {n:5d}  {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
