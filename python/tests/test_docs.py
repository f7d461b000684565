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
