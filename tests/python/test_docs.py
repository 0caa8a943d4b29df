"""The documentation's reference cannot miss a name or a key: its lists come from
docs/_ext/docgen.py (run by the docs build, scripts/docs.sh), and these tests compare
what docgen writes with the package and the scenario validator, without building the site."""

from __future__ import annotations

import importlib
import inspect
import pkgutil
import re
import sys
from pathlib import Path

import pytest

import millipede as mp
from millipede import spec

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "docs" / "_ext"))
docgen = importlib.import_module("docgen")


def _public(module) -> set[str]:
    """What a user can reach: dir() without underscores (the package), or the module's
    __all__, or its own public classes and functions."""
    if module is mp:
        return {n for n in dir(mp) if not n.startswith("_") and not inspect.ismodule(getattr(mp, n))}
    if hasattr(module, "__all__"):
        return set(module.__all__)
    return {
        n
        for n, o in vars(module).items()
        if not n.startswith("_") and (inspect.isclass(o) or inspect.isfunction(o)) and o.__module__ == module.__name__
    }


def _documented(page: str) -> set[str]:
    return set(re.findall(r"^\.\. (?:auto\w+|py:\w+):: (?:[\w.]+\.)?(\w+)$", page, re.M))


def test_every_public_name_of_millipede_is_in_the_reference():
    pages = docgen.python_reference()
    assert "millipede" in pages
    missing = _public(mp) - _documented(pages["millipede"])
    assert not missing, f"not in the reference: {sorted(missing)}"
    # the compiled classes are among them
    assert {"World", "Millipede", "WorldParams", "MillipedeParams", "Recorder", "step_all"} <= _documented(
        pages["millipede"]
    )


def test_every_submodule_and_its_names_are_in_the_reference():
    pages = docgen.python_reference()
    skipped = []
    for info in pkgutil.walk_packages(mp.__path__, "millipede."):
        name = info.name
        if any(part.startswith("_") for part in name.split(".")[1:]):
            continue
        try:
            module = importlib.import_module(name)
        except ImportError:  # an extra that is not installed here
            skipped.append(name)
            continue
        assert name in pages, f"no reference page for {name}"
        missing = _public(module) - _documented(pages[name])
        assert not missing, f"{name}: not in the reference: {sorted(missing)}"
    assert len(pages) >= 10, sorted(pages)


def _format_sections(text: str) -> dict[str, set[str]]:
    """{heading: the keys of its table} of the generated format page."""
    sections: dict[str, set[str]] = {}
    current = None
    for line in text.splitlines():
        if line.startswith("#"):
            current = line.lstrip("#").strip()
            sections.setdefault(current, set())
        elif line.startswith("| `") and current is not None:
            sections[current].add(line.split("`")[1])
    return sections


def test_every_scenario_key_is_in_the_format_table():
    sections = _format_sections(docgen.scenario_format())
    assert sections["Top level"] == spec._TOP
    assert sections["`[height_field]`"] == spec._HEIGHT_FIELD[0]
    assert sections["`[[food]]`"] == spec._FOOD[0]
    assert sections["`[[millipedes]]`"] == spec._CREATURE
    assert sections["`[run]`"] == spec._RUN
    for kind, (allowed, _) in spec._SHAPES.items():
        assert sections[f'`kind = "{kind}"`'] == allowed, kind
    assert sections["`[world]`: WorldParams"] == {n for n, _ in mp.WorldParams.fields()}
    assert sections["`params`: MillipedeParams"] == {n for n, _ in mp.MillipedeParams.fields()}


def test_the_format_table_gives_each_field_its_default_and_range():
    rows = {
        line.split("`")[1]: [c.strip() for c in line.strip("|").split("|")]
        for line in docgen.scenario_format().splitlines()
        if line.startswith("| `")
    }
    assert rows["segments"][1:5] == ["int", "", "20", "[2, 1000000]"]
    assert rows["segment_length"][1:5] == ["number", "m", "0.01", "(0, 10]"]
    assert rows["integrator"][3] == '"implicit"'
    assert rows["radius"][2] == "m"


def test_key_docs_has_no_stale_entry():
    keys = docgen.scenario_keys()
    known = {f"{where}.{k}" if where else k for where, ks in keys.items() for k in ks}
    assert set(spec.KEY_DOCS) == known


def test_every_public_header_is_on_the_cpp_page():
    page = docgen.cpp_headers()
    for h in (ROOT / "cpp" / "include" / "millipede").glob("*.hpp"):
        assert f"cpp/include/millipede/{h.name}" in page


@pytest.mark.skipif(not (ROOT / "build" / "docs" / "html" / "objects.inv").exists(), reason="docs not built")
def test_the_built_index_has_every_name():
    from sphinx.util.inventory import InventoryFile

    with open(ROOT / "build" / "docs" / "html" / "objects.inv", "rb") as f:
        inv = InventoryFile.load(f, "", lambda base, uri: uri)
    names = {n for entries in inv.values() for n in entries} if isinstance(inv, dict) else {item.name for item in inv}
    missing = {f"millipede.{n}" for n in _public(mp)} - names - {"millipede.sweep"}  # mp.sweep: the module's id
    assert not missing, sorted(missing)
