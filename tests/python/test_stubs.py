"""The type stubs (python/ddmr/__init__.pyi, installed next to the module) name exactly what the
module has, and every public function and class has a docstring."""
import ast
import pathlib

import ddmr

STUB = pathlib.Path(ddmr.__file__).with_name("__init__.pyi")


def stub_tree():
    return ast.parse(STUB.read_text())


def test_the_stub_is_next_to_the_module_and_names_every_public_name():
    tree = stub_tree()
    names = {n.name for n in tree.body if isinstance(n, (ast.FunctionDef, ast.ClassDef))}
    assert names == set(ddmr.__all__)


def test_the_stubs_classes_have_the_modules_members():
    for node in stub_tree().body:
        if not isinstance(node, ast.ClassDef):
            continue
        cls = getattr(ddmr, node.name)
        members = {n.name for n in node.body if isinstance(n, ast.FunctionDef)}
        members |= {n.target.id for n in node.body if isinstance(n, ast.AnnAssign)}
        if node.name == "InputError":  # its fields are set on each instance
            e = ddmr.InputError("x")
            try:
                ddmr.preset("nope")
            except ddmr.InputError as err:
                e = err
            assert all(hasattr(e, m) for m in members), node.name
            continue
        public = {m for m in dir(cls) if not m.startswith("_")}
        assert public == {m for m in members if not m.startswith("_")}, node.name


def test_every_public_name_has_a_docstring():
    for name in ddmr.__all__:
        assert getattr(ddmr, name).__doc__, name
