"""The package as an editor and help() see it: stubs that match the
compiled module, py.typed, docstrings that give units."""

from __future__ import annotations

import ast
import inspect
import pathlib

import swayid
from swayid import _swayid

PACKAGE = pathlib.Path(swayid.__file__).parent


def test_stubs_cover_the_compiled_module():
    tree = ast.parse((PACKAGE / "_swayid.pyi").read_text())
    stubbed = {node.name for node in tree.body
               if isinstance(node, (ast.FunctionDef, ast.ClassDef))}
    compiled = {name for name in dir(_swayid) if not name.startswith("_")}
    assert stubbed == compiled
    classes = {node.name: node for node in tree.body if isinstance(node, ast.ClassDef)}
    for name, node in classes.items():
        members = {m.name for m in node.body if isinstance(m, ast.FunctionDef)}
        public = {m for m in dir(getattr(_swayid, name)) if not m.startswith("_")}
        assert members - {"__len__"} == public, name
    assert (PACKAGE / "py.typed").is_file()


def test_docstrings_carry_units():
    assert "Hz" in inspect.getdoc(swayid.frf) and "deg" in inspect.getdoc(swayid.frf)
    assert "N·m/rad" in inspect.getdoc(swayid.fit)
    assert "kg" in inspect.getdoc(swayid.simulate)
    assert "Hz" in swayid.Frf.f_hz.__doc__
    assert "degrees" in swayid.Frf.phase_deg.__doc__
    assert "Hz" in swayid.Recording.sample_rate_hz.__doc__
    for name in swayid.__all__:
        assert inspect.getdoc(getattr(swayid, name)), name
