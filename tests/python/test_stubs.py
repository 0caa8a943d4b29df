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
    for cls in (mp.World, mp.Millipede, mp.MillipedeParams, mp.WorldParams, mp.Energy, mp.Recorder, mp.Box,
                mp.Sphere, mp.Cylinder, mp.Mesh, mp.Perception, mp.BrainControl, mp.Food, mp.Event):
        node = classes[cls.__name__]
        in_stub = {n.name for n in node.body if isinstance(n, ast.FunctionDef)}
        in_stub |= {n.target.id for n in node.body if isinstance(n, ast.AnnAssign)}
        public = {name for name, _ in inspect.getmembers(cls) if not name.startswith("_")}
        assert public <= in_stub, public - in_stub
