"""The type stubs describe the module that is really there: the same names, classes,
members and parameters; every public object has a docstring; the package is marked typed."""

from __future__ import annotations

import ast
import inspect
from pathlib import Path

import dexhand
from dexhand import _dexhand

PACKAGE = Path(dexhand.__file__).parent
STUB = ast.parse((PACKAGE / "_dexhand.pyi").read_text())


def public(names) -> set:
    return {n for n in names if not n.startswith("__")}


def stub_top_level() -> dict:
    """Top-level stub names -> node (type aliases and typed dicts, which start with ``_``
    and exist only for type checkers, left out)."""
    out = {}
    for node in STUB.body:
        if isinstance(node, ast.ClassDef) and node.name.startswith("_"):
            continue
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            out[node.name] = node
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            out[node.target.id] = node
        elif isinstance(node, ast.Assign):
            for t in node.targets:
                if isinstance(t, ast.Name) and not t.id.startswith("_"):
                    out[t.id] = node
    return out


def typed_dict_keys(name: str) -> list:
    """The keys of the stub's typed dict ``name``."""
    (node,) = [n for n in STUB.body if isinstance(n, ast.ClassDef) and n.name == name]
    return [n.target.id for n in node.body if isinstance(n, ast.AnnAssign)]


def stub_parameters(fn: ast.FunctionDef) -> tuple:
    """(positional names, keyword-only names, has **kwargs) of a stub function; the keys of
    ``**kwargs: Unpack[TypedDict]`` count as keyword-only names."""
    positional = [a.arg for a in fn.args.posonlyargs + fn.args.args if a.arg != "self"]
    keyword_only = [a.arg for a in fn.args.kwonlyargs]
    kwarg = fn.args.kwarg
    if kwarg is not None and isinstance(kwarg.annotation, ast.Subscript):
        if getattr(kwarg.annotation.value, "id", None) == "Unpack":
            keyword_only += typed_dict_keys(kwarg.annotation.slice.id)
    return positional, keyword_only, kwarg is not None


def runtime_parameters(obj) -> tuple:
    """(positional names, has **kwargs) of a runtime callable, from its text signature."""
    sig = inspect.signature(obj)
    names = [
        p.name
        for p in sig.parameters.values()
        if p.kind in (p.POSITIONAL_ONLY, p.POSITIONAL_OR_KEYWORD) and p.name != "self"
    ]
    return names, any(p.kind == p.VAR_KEYWORD for p in sig.parameters.values())


def test_top_level_names_match() -> None:
    stub = stub_top_level()
    runtime = public(dir(_dexhand)) - {"_dexhand"}
    assert set(stub) - {"__version__"} == runtime
    assert "__version__" in stub and isinstance(_dexhand.__version__, str)


def test_functions_have_the_stubbed_parameters() -> None:
    for name, node in stub_top_level().items():
        if isinstance(node, ast.FunctionDef):
            positional, _, _ = stub_parameters(node)
            assert runtime_parameters(getattr(_dexhand, name))[0] == positional, name


def test_classes_have_the_stubbed_members_and_parameters() -> None:
    for name, node in stub_top_level().items():
        if not isinstance(node, ast.ClassDef) or name == "DexhandError":
            continue
        cls = getattr(_dexhand, name)
        # a constructor (`__init__`) is stubbed for type checkers; dir() has no public twin
        stubbed = {
            n.name: n
            for n in node.body
            if isinstance(n, ast.FunctionDef) and not n.name.startswith("_")
        }
        runtime = {n for n in public(dir(cls)) if not n.startswith("_")}
        assert set(stubbed) == runtime, name
        for member, fn in stubbed.items():
            attr = inspect.getattr_static(cls, member)
            is_property = any(isinstance(d, ast.Name) and d.id == "property" for d in fn.decorator_list)
            assert is_property == (not callable(getattr(cls, member)) or inspect.isdatadescriptor(attr)), member
            if is_property:
                continue
            positional, keyword_only, kwargs = stub_parameters(fn)
            runtime_positional, runtime_kwargs = runtime_parameters(getattr(cls, member))
            assert runtime_positional == positional, f"{name}.{member}"
            if runtime_kwargs:
                # **options: the stub spells each option out
                assert set(keyword_only) == set(_dexhand.IK_OPTIONS), f"{name}.{member}"


def test_every_public_object_has_a_docstring() -> None:
    for name in public(dir(_dexhand)):
        obj = getattr(_dexhand, name)
        if callable(obj):
            assert (obj.__doc__ or "").strip(), name
        if inspect.isclass(obj):
            for member in public(dir(obj)):
                if member.startswith("_") or member in dir(Exception):
                    continue
                assert (getattr(obj, member).__doc__ or "").strip(), f"{name}.{member}"
    for fn in (dexhand.control.list, dexhand.control.run, dexhand.control.run_with_metrics,
               dexhand.control.keys, dexhand.control.descriptions):
        assert (fn.__doc__ or "").strip()
    assert (dexhand.__doc__ or "").strip() and (dexhand.control.__doc__ or "").strip()


def test_package_is_typed_and_exports_what_it_says() -> None:
    assert (PACKAGE / "py.typed").is_file()
    for name in dexhand.__all__:
        assert hasattr(dexhand, name), name
    assert dexhand.Hand is _dexhand.Hand and dexhand.Hand.__module__ == "dexhand"
    assert sorted(dexhand.METHODS) == sorted(
        ["transpose", "pinv", "dls", "dls-values", "sdls", "reduced-sdls",
         "reduced-sdls-exact", "esdls", "esdls-estimate", "reduced-esdls"]
    )
