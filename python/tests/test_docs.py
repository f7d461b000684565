"""docs/python.md's complete example runs as written (from the source folder)."""

import os
import re
from pathlib import Path

SOURCE = Path(os.environ.get("ANEMONE_SOURCE_DIR", Path(__file__).resolve().parents[2]))


def test_the_complete_example_in_docs_python_md_runs(monkeypatch, capsys):
    text = (SOURCE / "docs/python.md").read_text()
    section = text.split("## A complete example", 1)[1]
    code = re.search(r"```python\n(.*?)```", section, re.S).group(1)
    monkeypatch.chdir(SOURCE)
    exec(compile(code, "docs/python.md", "exec"), {})
    printed = capsys.readouterr().out
    assert "fig16-fish-pass" in printed
    assert "SceneError:" in printed
    assert "frames (4, " in printed


def test_the_type_stubs_declare_every_public_name():
    """__init__.pyi against the module itself: every name in __all__, and every public method
    and property of its classes, is declared (a name added without its type fails here).
    Constructors are not compared: pybind11 gives every class one, even those Python cannot
    construct."""
    import ast
    import inspect

    import anemone
    stub = ast.parse((Path(anemone.__file__).parent / "__init__.pyi").read_text())
    declared = {}
    for node in stub.body:
        if isinstance(node, ast.ClassDef):
            members = set()
            for item in node.body:
                if isinstance(item, (ast.FunctionDef, ast.AsyncFunctionDef)):
                    members.add(item.name)
                elif isinstance(item, ast.AnnAssign):
                    members.add(item.target.id)
            declared[node.name] = members
        elif isinstance(node, ast.FunctionDef):
            declared[node.name] = set()
    missing = [name for name in anemone.__all__ if name not in declared]
    for name in anemone.__all__:
        value = getattr(anemone, name)
        if inspect.isclass(value) and not issubclass(value, Exception):
            for member in dir(value):
                if member.startswith("_") and not (member == "__len__" and member in vars(value)):
                    continue
                if member not in declared.get(name, set()):
                    missing.append(f"{name}.{member}")
    assert not missing, f"not in __init__.pyi: {missing}"
