"""The typed stubs (python/neuromech/_core.pyi) list every public name of the extension."""

from __future__ import annotations

import ast
from pathlib import Path

from neuromech import _core

STUB = Path(__file__).resolve().parents[2] / "python" / "neuromech" / "_core.pyi"


def test_stub_names_match_the_extension() -> None:
    tree = ast.parse(STUB.read_text())
    declared = {n.name for n in tree.body if isinstance(n, (ast.ClassDef, ast.FunctionDef))}
    declared |= {
        t.target.id
        for t in tree.body
        if isinstance(t, ast.AnnAssign) and isinstance(t.target, ast.Name)
    }
    declared = {n for n in declared if not n.startswith("_")}
    public = {n for n in dir(_core) if not n.startswith("_")}
    assert public - declared == set(), (
        f"missing from _core.pyi (regenerate with pybind11-stubgen): {sorted(public - declared)}"
    )
    assert declared - public == set(), f"stale in _core.pyi: {sorted(declared - public)}"
