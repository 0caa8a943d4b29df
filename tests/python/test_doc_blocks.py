"""Every code block of README.md and docs/ runs as written (issue 32).

A fenced block's info string says what it is: ```python blocks run, in the order of their
document and in one namespace per document, in a scratch folder; ```toml blocks parse,
and load as a scenario (or, with run/seeds/[grid], as a sweep SPEC); a file name after the
language (```toml my_world.toml) also writes the block there for the blocks after it;
```sh blocks run line by line, and each line must be a ``millipede`` command: ``run``
(for at most 1 simulated second), ``info``, ``version`` and ``sweep`` run, ``view`` (which
serves until stopped) is parsed only. A block marked ``no-test`` in its info string
(```sh no-test: builds, installs, long studies) is not run, and neither are blocks without
a language (program output, diagrams) or MyST directives (```{toctree}). The README's
```cpp block is compiled and run against the installed C++ package
(test_readme_cpp_block_compiles_and_runs).
"""

from __future__ import annotations

import importlib
import os
import re
import shlex
import shutil
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest

try:
    import tomllib
except ImportError:  # Python < 3.11
    import tomli as tomllib

ROOT = Path(__file__).resolve().parents[2]
FENCE = re.compile(r"^(?P<indent> *)```(?P<info>[^\n`]*)\n(?P<body>.*?)^(?P=indent)```[ \t]*$", re.M | re.S)
RUN_LANGUAGES = {"python", "toml", "sh", "cpp"}
OPTIONAL = {"gymnasium", "viser", "pandas", "h5py", "matplotlib", "pyarrow", "dask"}


@dataclass
class Block:
    path: Path
    line: int
    language: str
    words: list[str]
    body: str

    @property
    def tested(self) -> bool:
        return self.language in RUN_LANGUAGES and "no-test" not in self.words

    def __str__(self) -> str:
        return f"{self.path.relative_to(ROOT)}:{self.line}"


def documents() -> list[Path]:
    docs = [
        p
        for p in sorted((ROOT / "docs").rglob("*.md"))
        if not {"generated", "_ext", "gallery", "_build"} & set(p.relative_to(ROOT / "docs").parts)
    ]
    return [ROOT / "README.md"] + docs


def blocks(path: Path) -> list[Block]:
    text = path.read_text()
    out = []
    for m in FENCE.finditer(text):
        info = m.group("info").strip()
        if info.startswith("{"):
            continue  # a MyST directive
        words = info.split()
        body = "\n".join(line[len(m.group("indent")) :] for line in m.group("body").splitlines())
        out.append(Block(path, text.count("\n", 0, m.start()) + 1, words[0] if words else "", words[1:], body))
    return out


def _millipede(argv: list[str], cwd: Path, block: Block) -> None:
    from millipede.cli import build_parser

    command = argv[0] if argv else ""
    if command == "view":
        build_parser().parse_args(argv)  # parses; serving would not return
        return
    if command == "run":
        if "--seconds" in argv:
            i = argv.index("--seconds")
            argv[i + 1] = str(min(float(argv[i + 1]), 1.0))
        else:
            argv += ["--seconds", "1"]
        argv.append("--quiet")
    elif command not in ("info", "version", "sweep"):
        pytest.fail(f"{block}: millipede {command}: not a command this test runs (mark the block no-test)")
    out = subprocess.run(
        [sys.executable, "-m", "millipede", *argv],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=300,
        env={**os.environ, "MPLBACKEND": "Agg"},
    )
    assert out.returncode == 0, f"{block}: millipede {shlex.join(argv)}\n{out.stdout}\n{out.stderr}"


def _run_sh(block: Block, cwd: Path) -> None:
    for line in block.body.splitlines():
        argv = shlex.split(line, comments=True)
        if not argv:
            continue
        if argv[0] != "millipede":
            pytest.fail(f"{block}: {line.strip()!r} is not a millipede command (mark the block no-test)")
        _millipede(argv[1:], cwd, block)


def _run_toml(block: Block, cwd: Path) -> None:
    import millipede as mp

    sweep = importlib.import_module("millipede.sweep")  # mp.sweep, the function, shadows the module

    data = tomllib.loads(block.body)
    name = next((w for w in block.words if w.endswith(".toml")), None)
    path = cwd / (name or "block.toml")
    path.write_text(block.body)
    if "grid" in data and set(data) <= {"run", "seeds", "grid"}:
        sweep.load_spec(path)
    else:
        mp.load_scenario(path)
    if name is None:
        path.unlink()


def _run_python(block: Block, namespace: dict) -> None:
    try:
        exec(compile(block.body, str(block), "exec"), namespace)  # noqa: S102
    except ModuleNotFoundError as e:
        if e.name and e.name.split(".")[0] in OPTIONAL:
            pytest.skip(f"{block}: needs {e.name}")
        raise


@pytest.mark.parametrize("path", documents(), ids=lambda p: str(p.relative_to(ROOT)))
def test_code_blocks_run(path, tmp_path, monkeypatch):
    (tmp_path / "examples").symlink_to(ROOT / "examples")  # the paths the blocks name, from the top
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("MPLBACKEND", "Agg")
    namespace: dict = {"__name__": "__doc_block__"}
    for block in blocks(path):
        if not block.tested or block.language == "cpp":
            continue
        if block.language == "python":
            _run_python(block, namespace)
        elif block.language == "toml":
            _run_toml(block, tmp_path)
        elif block.language == "sh":
            _run_sh(block, tmp_path)


def test_blocks_are_counted():
    all_blocks = [b for p in documents() for b in blocks(p)]
    tested = [b for b in all_blocks if b.tested]
    by_language: dict[str, int] = {}
    for b in tested:
        by_language[b.language] = by_language.get(b.language, 0) + 1
    print(f"{len(tested)} of {len(all_blocks)} code blocks run: {by_language}")
    assert len(tested) >= 20, by_language
    # a language this test does not know, or a typo in no-test, would pass silently
    for b in all_blocks:
        assert b.language in RUN_LANGUAGES | {"", "cmake", "text", "console"}, f"{b}: ```{b.language}"
        assert set(b.words) <= {"no-test"} or b.language == "toml", f"{b}: {b.words}"


def test_readme_cpp_block_compiles_and_runs(tmp_path):
    import millipede

    cpp = [b for b in blocks(ROOT / "README.md") if b.language == "cpp"]
    assert len(cpp) == 1 and "int main" in cpp[0].body
    try:
        cmake_dir = millipede.cmake_dir()
    except FileNotFoundError:
        pytest.skip("this millipede has no C++ package (not installed from a wheel)")
    if shutil.which("cmake") is None and not Path(sys.executable).with_name("cmake").exists():
        pytest.skip("no cmake")
    cmake = shutil.which("cmake") or str(Path(sys.executable).with_name("cmake"))
    (tmp_path / "readme.cpp").write_text(cpp[0].body)
    (tmp_path / "CMakeLists.txt").write_text(
        "cmake_minimum_required(VERSION 3.18)\nproject(readme LANGUAGES CXX)\n"
        "find_package(millipede CONFIG REQUIRED)\nadd_executable(readme readme.cpp)\n"
        "target_link_libraries(readme PRIVATE millipede::millipede)\n"
    )
    build = tmp_path / "build"
    for argv in (
        [cmake, "-S", str(tmp_path), "-B", str(build), "-DCMAKE_BUILD_TYPE=Release", f"-Dmillipede_DIR={cmake_dir}"],
        [cmake, "--build", str(build)],
    ):
        out = subprocess.run(argv, capture_output=True, text=True, timeout=600)
        assert out.returncode == 0, out.stdout + out.stderr
    out = subprocess.run([str(build / "readme")], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stdout + out.stderr
    assert "head" in out.stdout
