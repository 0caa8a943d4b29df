"""The shape of the C++ sources (issue 26; design.md, "Layers"), checked over the files
themselves by scripts/code_shape.py: the layers' includes, the step's length, and no function
or file past the sizes a reader can hold."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "scripts"))
import code_shape  # noqa: E402

MAX_FUNCTION = 120  # lines, signature to closing brace
MAX_FILE = 800


@pytest.fixture(scope="module")
def includes():
    return code_shape.includes(ROOT)


@pytest.fixture(scope="module")
def functions():
    return code_shape.all_functions(ROOT)


def test_the_layers_exist():
    src = ROOT / "cpp" / "src"
    for layer in ["util", "geometry", "state", "rules", "mechanics", "mechanics/native", "step"]:
        assert (src / layer).is_dir(), layer


def test_no_mechanics_file_includes_the_rules_the_step_or_the_world(includes):
    bad = [
        (f, i)
        for f, lst in includes.items()
        if f.startswith("mechanics/")
        for i in lst
        if i.startswith(("rules/", "step/")) or i == "world_impl.hpp"
    ]
    assert not bad, bad


def test_no_rules_file_includes_the_mechanics(includes):
    bad = [(f, i) for f, lst in includes.items() if f.startswith("rules/") for i in lst if i.startswith("mechanics/")]
    assert not bad, bad


def test_the_lower_layers_include_nothing_above_them(includes):
    # util, geometry and state know nothing of the rules, the mechanics, the step or the world
    above = ("rules/", "mechanics/", "step/", "world_impl.hpp")
    bad = [
        (f, i)
        for f, lst in includes.items()
        if f.startswith(("util/", "geometry/", "state/")) and not f.startswith("state/blob")
        for i in lst
        if i.startswith(above)
    ]
    assert not bad, bad


def _one(functions, name):
    found = [f for f in functions if f.name == name]
    assert len(found) == 1, (name, found)
    return found[0]


def test_the_step_lists_its_stages_in_at_most_40_lines(functions):
    assert _one(functions, "Stepper::step").lines <= 40


def test_step_until_is_at_most_about_20_lines(functions):
    assert _one(functions, "World::step_until").lines <= 22


def test_no_function_in_the_sources_is_over_120_lines(functions):
    # (cpp/include/millipede/params.hpp's `fields` is a table of every parameter, not code)
    long = [
        (f.path, f.name, f.lines)
        for f in functions
        if f.lines > MAX_FUNCTION and f.path.startswith(("cpp/src", "bindings"))
    ]
    assert not long, long


def test_no_file_is_over_800_lines():
    long = [(p, n) for p, n in code_shape.file_lengths(ROOT) if n > MAX_FILE]
    assert not long, long


def test_the_checker_finds_functions_and_includes(tmp_path):
    # the checker itself: a function of known length, a lambda inside it, a class's inline member
    src = tmp_path / "cpp" / "src" / "mechanics"
    src.mkdir(parents=True)
    (src / "a.cpp").write_text(
        '#include "rules/x.hpp"\nnamespace m {\nint f(int a) {\n  auto g = [&] { return a; };\n'
        "  return g();\n}\nstruct S {\n  int h() const { return 1; }\n};\n}  // namespace m\n"
    )
    (tmp_path / "cpp" / "src" / "rules").mkdir()
    (tmp_path / "cpp" / "src" / "rules" / "x.hpp").write_text("#pragma once\n")
    fs = {f.name: f.lines for f in code_shape.functions(src / "a.cpp", "a.cpp")}
    assert fs == {"f": 4, "h": 1}
    assert code_shape.includes(tmp_path)["mechanics/a.cpp"] == ["rules/x.hpp"]
