"""examples/first_sweep.py, run as a user runs it, against the test server."""

import subprocess
import sys
from pathlib import Path

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "first_sweep.py"
# The example's sweep: 4 runs of 2 periods, about 10 s on 2 cores; 300 s fails only a hang.
EXAMPLE_S = 300


def test_first_sweep_writes_its_figure(server, tmp_path):
    png = tmp_path / "moduli.png"
    done = subprocess.run(
        [sys.executable, str(EXAMPLE), str(png), "--url", server.url],
        capture_output=True,
        text=True,
        timeout=EXAMPLE_S,
    )
    assert done.returncode == 0, done.stderr
    assert f"wrote {png}" in done.stdout
    assert png.read_bytes().startswith(b"\x89PNG\r\n\x1a\n") and png.stat().st_size > 1000


NOTEBOOK = EXAMPLE.with_suffix(".ipynb")


def test_the_notebook_runs_cell_by_cell_and_draws_its_figure(server, tmp_path, monkeypatch):
    import nbformat
    from nbclient import NotebookClient

    # The kernel inherits this environment: the server's URL, and first_sweep.py importable
    # from a working directory that is not the repository's (the PNG lands in tmp_path).
    monkeypatch.setenv("RHEOLAB_URL", server.url)
    monkeypatch.setenv("PYTHONPATH", str(EXAMPLE.parent))
    notebook = nbformat.read(NOTEBOOK, as_version=4)
    NotebookClient(notebook, timeout=EXAMPLE_S, kernel_name="python3", resources={"metadata": {"path": str(tmp_path)}}).execute()
    outputs = [o for cell in notebook.cells if cell.cell_type == "code" for o in cell.outputs]
    assert not [o for o in outputs if o.output_type == "error"], outputs
    shown = [o.get("data", {}).get("text/plain", "") for o in outputs]
    assert any("gamma0 (-)" in text and "G' (Pa)" in text for text in shown), "the moduli table is shown"
    assert any("image/png" in o.get("data", {}) for o in outputs), "the last cell shows the figure"
    png = tmp_path / "moduli.png"
    assert png.read_bytes().startswith(b"\x89PNG\r\n\x1a\n") and png.stat().st_size > 1000
