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
