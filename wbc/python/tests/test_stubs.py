"""The type stubs describe the extension module as built: every class and function it has is in
wbc/_wbc.pyi with the same parameters, and nothing in the stubs is missing from the module."""

import ast
import inspect
from pathlib import Path

import wbc
from wbc import _wbc

STUBS = Path(wbc.__file__).with_name("_wbc.pyi")


def stub_names():
    tree = ast.parse(STUBS.read_text())
    functions, classes = {}, {}
    for node in tree.body:
        if isinstance(node, ast.FunctionDef):
            functions[node.name] = [a.arg for a in node.args.args]
        elif isinstance(node, ast.ClassDef):
            members = {n.name: n for n in node.body if isinstance(n, ast.FunctionDef)}
            members.update({n.target.id: n for n in node.body
                            if isinstance(n, ast.AnnAssign) and isinstance(n.target, ast.Name)})
            classes[node.name] = members
    return functions, classes


def test_every_function_and_class_is_in_the_stubs_and_back():
    functions, classes = stub_names()
    public = {n for n in dir(_wbc) if not n.startswith("_")}
    module_functions = {n for n in public if inspect.isbuiltin(getattr(_wbc, n))}
    module_classes = {n for n in public if inspect.isclass(getattr(_wbc, n))}
    assert module_functions == set(functions), module_functions ^ set(functions)
    assert module_classes == set(classes), module_classes ^ set(classes)


def test_function_parameters_match_the_stubs():
    functions, _ = stub_names()
    for name, params in functions.items():
        sig = inspect.signature(getattr(_wbc, name))
        assert list(sig.parameters) == params, name


def test_class_members_are_in_the_stubs():
    _, classes = stub_names()
    for name, members in classes.items():
        cls = getattr(_wbc, name)
        if issubclass(cls, BaseException):
            continue
        ours = {n for n in vars(cls) if not n.startswith("_")}
        stubbed = {n for n in members if not n.startswith("_")}
        assert ours == stubbed, (name, ours ^ stubbed)
