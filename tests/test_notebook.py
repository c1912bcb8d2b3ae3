"""examples/tour.ipynb executes from top to bottom and shows an automaton,
the grid and a replay; it is stored without outputs."""

from __future__ import annotations

import pytest
from conftest import IN_CI, ROOT, require_module, require_tool

EXAMPLES = ROOT / "examples"
TOUR = EXAMPLES / "tour.ipynb"


def _kernel() -> str:
    """The name of a Python kernel; skip locally when there is none, fail in CI."""
    require_module("nbclient")
    require_module("ipykernel")
    from jupyter_client.kernelspec import KernelSpecManager

    if "python3" in KernelSpecManager().find_kernel_specs():
        return "python3"
    msg = "no Jupyter kernel `python3` (pip install -e '.[test]' installs ipykernel)"
    if IN_CI:
        pytest.fail(msg + " -- CI must have it", pytrace=False)
    pytest.skip(msg)


def execute(nb):
    """``nb`` run in a fresh kernel from examples/; a cell that raises fails the call.

    No cell has a time limit (the notebook's work is fixed); the kernel's
    start and each cell's last output are waited for up to ten minutes, so a
    busy machine loses no output."""
    from nbclient import NotebookClient

    NotebookClient(
        nb,
        kernel_name=_kernel(),
        resources={"metadata": {"path": str(EXAMPLES)}},
        allow_errors=False,
        timeout=None,
        startup_timeout=600,
        iopub_timeout=600,
        raise_on_iopub_timeout=True,
    ).execute()
    return nb


def _outputs(nb) -> list[dict]:
    return [out.get("data", {}) for cell in nb.cells if cell.cell_type == "code" for out in cell.outputs]


def test_the_tour_is_stored_without_outputs():
    nbformat = require_module("nbformat")
    nb = nbformat.read(TOUR, as_version=4)
    nbformat.validate(nb)
    code = [c for c in nb.cells if c.cell_type == "code"]
    assert code and all(c.outputs == [] and c.execution_count is None for c in code)


def test_the_tour_shows_an_automaton_the_grid_and_a_replay():
    nbformat = require_module("nbformat")
    require_tool("dot")
    require_tool("neato")
    nb = execute(nbformat.read(TOUR, as_version=4))
    shown = _outputs(nb)
    svgs = [d["image/svg+xml"] for d in shown if "image/svg+xml" in d]
    # robot 1 (34 states), its window and the Small Factory's supervisor: dot pictures of automata
    assert sum('class="node"' in s and "<title>0</title>" in s for s in svgs) >= 3
    assert any("<title>c70</title>" in s and ">robot 1<" in s for s in svgs)  # the grid and its legend
    replays = [d for d in shown if 'class="robot"' in d.get("image/svg+xml", "")]
    assert len(replays) == 1 and replays[0]["text/html"].startswith("<iframe srcdoc=")
    assert "&lt;!DOCTYPE html&gt;" in replays[0]["text/html"]
    texts = "\n".join(d.get("text/plain", "") for d in shown)
    assert "PLANT 21250, SPEC 19448, SUPER 18715 states" in texts  # the paper's 21,250 and 18,715
    assert "Run(delivered after 53 events" in texts
    assert "Automaton('SUPER', states=12, transitions=24" in texts  # TCT's SUPER (12,24)


def test_a_cell_that_raises_fails_the_test():
    nbformat = require_module("nbformat")
    from nbclient.exceptions import CellExecutionError

    nb = nbformat.v4.new_notebook(
        cells=[nbformat.v4.new_code_cell("1 + 1"), nbformat.v4.new_code_cell("raise ValueError('broken cell')")]
    )
    with pytest.raises(CellExecutionError, match="broken cell"):
        execute(nb)
