#!/usr/bin/env bash
# The Python client's tests (clients/python/tests) against the real server: installs the
# client with its pinned dependencies into the venv target/client-venv (made again only when
# missing, or when the pins below or the client's pyproject.toml changed), then runs its
# pytest suite, which starts `rheolab serve` from RHEOLAB_BIN (default target/debug/rheolab:
# build it first) and runs examples/first_sweep.py and its notebook. Arguments go to pytest, e.g.
# `tools/python-client.sh -k dataset`.
set -euo pipefail
cd "$(dirname "$0")/.."

# The client's dependencies and the test runner, pinned (pyproject.toml gives the client's
# lower bounds), and setuptools, its build backend, so that installing it again needs no index.
pins=(httpx==0.28.1 pandas==3.1.1 tqdm==4.70.1 matplotlib==3.11.2 pytest==9.2.0 setuptools==84.2.1
  nbformat==5.11.1 nbclient==0.11.0 ipykernel==7.4.0)
venv=target/client-venv
# The venv is made again when the pins or the client's pyproject.toml (its dependencies) change.
stamp="${pins[*]} $(sha256sum clients/python/pyproject.toml | cut -d' ' -f1)"
if [ "$(cat "$venv/stamp" 2>/dev/null)" != "$stamp" ]; then
  echo "tools/python-client.sh: installing the client with ${pins[*]} in $venv" >&2
  rm -rf "$venv"
  python3 -m venv "$venv"
  "$venv/bin/pip" install --quiet --disable-pip-version-check "${pins[@]}" "./clients/python[plot]"
  echo "$stamp" >"$venv/stamp"
fi
# The client itself again on every run, from the tree as it is now (its dependencies are
# there). pip builds it in place: its build/ and egg-info are git-ignored.
"$venv/bin/pip" install --quiet --disable-pip-version-check --no-deps --no-build-isolation --force-reinstall \
  ./clients/python

# No bytecode or pytest cache in the tree.
export PYTHONDONTWRITEBYTECODE=1
exec "$venv/bin/pytest" -p no:cacheprovider clients/python/tests "$@"
