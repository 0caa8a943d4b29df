"""The README's Python snippets and examples/python run as they are written (in a scratch
folder: they write files)."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def test_readme_python_snippets_run(tmp_path, monkeypatch):
    text = (ROOT / "README.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, re.S)
    assert len(blocks) >= 2
    assert "log.obj" not in text  # a file that does not exist
    monkeypatch.chdir(tmp_path)
    namespace: dict = {}
    for block in blocks:
        exec(compile(block, "README.md", "exec"), namespace)  # noqa: S102
    assert (tmp_path / "walk.npz").exists()
    assert namespace["w"].time == pytest.approx(20.0)


EXAMPLES = sorted(p.name for p in (ROOT / "examples" / "python").glob("*.py"))


@pytest.mark.parametrize("name", EXAMPLES)
def test_python_examples_run(tmp_path, name):
    # the same millipede as this process imports (installed, or on PYTHONPATH): the child
    # inherits the environment; the gallery's examples draw figures (headless)
    if name in (
        "gears.py",
        "sweep.py",
        "walk.py",
        "centipede.py",
        "rough_terrain.py",
        "brain_mode.py",
        "integrators.py",
        "bullet_vs_native.py",
        "forage.py",
    ):
        pytest.importorskip("matplotlib")
    if name == "sweep.py":
        pytest.importorskip("pandas")
    out = subprocess.run(
        [sys.executable, str(ROOT / "examples" / "python" / name)],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=600,
        env={**os.environ, "MPLBACKEND": "Agg"},
    )
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip()
    if name in ("walk.py", "drop_on_ground.py", "forage.py"):
        assert "t = " in out.stdout
    if name == "walk.py":
        assert "t = 10.0 s" in out.stdout  # 10 simulated seconds, whatever dt is
    if name == "drop_on_ground.py":
        assert "t = 1.500 s" in out.stdout


def test_brain_docstring_names_a_real_method():
    import millipede as mp
    from millipede import brain

    names = re.findall(r"``(?:millipede|m|mp)\.(\w+)\(", brain.__doc__)
    assert names
    for name in names:
        assert hasattr(mp.Millipede, name), name
