"""The real service for the tests: `rheolab serve` on a fresh SQLite file in a temporary
directory, on a port the system picks, stopped at the end.

The binary is `RHEOLAB_BIN`, by default `target/debug/rheolab` of this repository (the one
`cargo build` makes).
"""

import os
import subprocess
import time
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import httpx
import pytest
from cases import REPO, TOKEN

BINARY = Path(os.environ.get("RHEOLAB_BIN", REPO / "target" / "debug" / "rheolab"))
# How long the server may take to start: it migrates a new database first, which takes well
# under a second; 30 s leaves room for a loaded machine.
START_S = 30.0


@dataclass
class Server:
    url: str


def _serve(directory: Path, token: str | None) -> Iterator[Server]:
    """Starts a server in `directory`, yields it once /api/v1/health answers, stops it."""
    directory.mkdir()
    log = directory / "serve.log"
    # Port 0: the system picks a free one, which the server prints. Two workers whatever the
    # machine's cores, so that a sweep's points run side by side everywhere alike.
    args = [str(BINARY), "serve", "--db", str(directory / "lab.db"), "--addr", "127.0.0.1:0", "--workers", "2"]
    # The server reads its token from RHEOLAB_TOKEN too: the caller's must not reach it.
    env = {k: v for k, v in os.environ.items() if k != "RHEOLAB_TOKEN"}
    if token is not None:
        args += ["--token", token]
    with log.open("w") as out:
        process = subprocess.Popen(args, stdout=out, stderr=subprocess.STDOUT, env=env)
    try:
        yield Server(_wait_until_up(process, log))
    finally:
        process.terminate()
        try:
            process.wait(timeout=10)  # it gives open requests 3 s at SIGTERM
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait()


def _wait_until_up(process: subprocess.Popen, log: Path) -> str:
    """The server's URL, read from its `listening on URL` line, once its health is `ok`."""
    deadline = time.monotonic() + START_S
    url = None
    while time.monotonic() < deadline:
        if process.poll() is not None:
            raise RuntimeError(f"rheolab serve exited {process.returncode}:\n{log.read_text()}")
        if url is None:
            lines = [line for line in log.read_text().splitlines() if line.startswith("listening on ")]
            url = lines[0].removeprefix("listening on ").strip() if lines else None
        if url is not None:
            try:
                if httpx.get(f"{url}/api/v1/health", timeout=2).status_code == 200:
                    return url
            except httpx.TransportError:
                pass
        time.sleep(0.05)
    raise RuntimeError(f"rheolab serve did not come up in {START_S} s:\n{log.read_text()}")


@pytest.fixture(scope="session")
def server(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Server]:
    """One server without a token (writes are taken from any non-browser client) for the
    whole session."""
    if not BINARY.is_file():
        pytest.fail(f"no rheolab binary at {BINARY}: build it (cargo build) or set RHEOLAB_BIN")
    yield from _serve(tmp_path_factory.mktemp("lab") / "open", token=None)


@pytest.fixture(scope="session")
def token_server(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Server]:
    """A server started with `--token TOKEN`."""
    yield from _serve(tmp_path_factory.mktemp("lab") / "guarded", token=TOKEN)
