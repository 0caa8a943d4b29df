"""The shipped .pyi stub matches the compiled module: every field, with its default."""

import ast
import inspect
from pathlib import Path

import millipede as mp
from millipede import _core

STUB = Path(_core.__file__).with_name("_core.pyi")


def stub_classes():
    tree = ast.parse(STUB.read_text())
    return {node.name: node for node in tree.body if isinstance(node, ast.ClassDef)}


def test_stub_and_py_typed_ship_with_the_package():
    assert STUB.exists()
    assert STUB.with_name("py.typed").exists()


def test_stub_lists_every_field_with_its_default():
    classes = stub_classes()
    for cls in (mp.MillipedeParams, mp.WorldParams):
        node = classes[cls.__name__]
        annotated = [n.target.id for n in node.body if isinstance(n, ast.AnnAssign)]
        names = [name for name, _ in cls.fields()]
        assert annotated == names
        init = next(n for n in node.body if isinstance(n, ast.FunctionDef) and n.name == "__init__")
        defaults = dict(zip([a.arg for a in init.args.kwonlyargs], init.args.kw_defaults))
        instance = cls()
        for name in names:
            assert ast.literal_eval(defaults[name]) == getattr(instance, name), name


def test_stub_names_every_public_method():
    classes = stub_classes()
    for cls in (
        mp.World,
        mp.Millipede,
        mp.MillipedeParams,
        mp.WorldParams,
        mp.Energy,
        mp.Profile,
        mp.Recorder,
        mp.Box,
        mp.Sphere,
        mp.Cylinder,
        mp.Mesh,
        mp.Perception,
        mp.BrainControl,
        mp.Food,
        mp.Event,
    ):
        node = classes[cls.__name__]
        in_stub = {n.name for n in node.body if isinstance(n, ast.FunctionDef)}
        in_stub |= {n.target.id for n in node.body if isinstance(n, ast.AnnAssign)}
        public = {name for name, _ in inspect.getmembers(cls) if not name.startswith("_")}
        assert public <= in_stub, public - in_stub


def _stub_docs():
    import importlib.util

    path = Path(__file__).resolve().parents[2] / "scripts" / "stub_docs.py"
    spec = importlib.util.spec_from_file_location("stub_docs", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_world_millipede_recorder_members_have_docstrings_in_the_stub():
    classes = stub_classes()
    for cls in (mp.World, mp.Millipede, mp.Recorder):
        node = classes[cls.__name__]
        undocumented = []
        body = node.body
        for k, n in enumerate(body):
            if isinstance(n, ast.FunctionDef):
                if any(isinstance(d, ast.Attribute) and d.attr == "setter" for d in n.decorator_list):
                    continue
                if ast.get_docstring(n) is None:
                    undocumented.append(n.name)
            elif isinstance(n, ast.AnnAssign):
                following = body[k + 1] if k + 1 < len(body) else None
                if not (
                    isinstance(following, ast.Expr)
                    and isinstance(following.value, ast.Constant)
                    and isinstance(following.value.value, str)
                ):
                    undocumented.append(n.target.id)
        assert not undocumented, f"{cls.__name__}: no docstring in the stub for {undocumented}"


def test_stub_docstrings_are_the_modules():
    # scripts/stub_docs.py writes help()'s docstrings into the stub; run it after changing one
    docs = _stub_docs()
    text = STUB.read_text()
    new, missing = docs.rewrite(text)
    assert not missing, missing
    assert new == text, "the stub's docstrings differ from the module's: run scripts/stub_docs.py"
