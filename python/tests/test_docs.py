"""docs/python.md and the adapters' docstring recipes, run: every ```python block of the page in
order in one session, in a temporary folder; every `::` block of trackopt.pymoo's docstring."""

from __future__ import annotations

import re
import textwrap

import trackopt.pymoo
from conftest import REPO


def python_blocks(markdown: str) -> list:
    return re.findall(r"```python\n(.*?)```", markdown, flags=re.S)


def literal_blocks(doc: str) -> list:
    """The indented blocks that follow a line ending in `::` (reStructuredText literal blocks)."""
    out = []
    lines = doc.splitlines()
    i = 0
    while i < len(lines):
        if lines[i].rstrip().endswith("::"):
            j = i + 1
            while j < len(lines) and not lines[j].strip():
                j += 1
            block = []
            while j < len(lines) and (not lines[j].strip() or lines[j].startswith("    ")):
                block.append(lines[j])
                j += 1
            out.append(textwrap.dedent("\n".join(block)))
            i = j
        else:
            i += 1
    return out


def test_the_python_page_runs(tmp_path, monkeypatch, capsys):
    blocks = python_blocks((REPO / "docs" / "python.md").read_text())
    assert len(blocks) >= 8
    monkeypatch.chdir(tmp_path)
    session: dict = {"__name__": "__docs__"}
    for k, code in enumerate(blocks):
        try:
            exec(compile(code, f"docs/python.md block {k + 1}", "exec"), session)
        except Exception as e:  # noqa: BLE001
            raise AssertionError(f"docs/python.md block {k + 1} fails: {e!r}\n{code}") from e
    out = capsys.readouterr().out
    assert "of the grid keeps every limit" in out and "OpenMDAO SLSQP" in out


def test_the_pymoo_docstring_recipes_run(tmp_path, monkeypatch):
    blocks = literal_blocks(trackopt.pymoo.__doc__)
    assert len(blocks) == 2
    monkeypatch.chdir(tmp_path)
    session: dict = {}
    for code in blocks:
        exec(compile(code, "trackopt.pymoo docstring", "exec"), session)
    assert session["result"].F.shape[1] == 2  # the second recipe's NSGA-II front
    assert session["front"].n_obj == 2
