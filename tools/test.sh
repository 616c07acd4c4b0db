#!/usr/bin/env bash
# The test command of the README: installs what the tests need when it is missing, then runs
# the tests: `cargo nextest run` and the doc tests where nextest is installed, else `cargo
# test` (any arguments go to `cargo test`, e.g. `tools/test.sh --lib kernel`), and, without
# arguments, the Python client's tests (tools/python-client.sh) after the Rust ones.
#
# What it installs, only when absent:
#   - Debian's `postgresql`: the server programs (initdb, pg_ctl) with which the
#     shared-database tests start a PostgreSQL server of their own;
#   - Debian's `chromium`: the browser the dashboard tests drive;
#   - Debian's `npm` (with Node.js), if there is no npm;
#   - npm `playwright-core` in tests/dashboard, by `npm ci` from its package-lock.json, with
#     PLAYWRIGHT_SKIP_BROWSER_DOWNLOAD=1 so that no browser is ever downloaded;
#   - Debian's `python3-venv` if python3 cannot make a venv, and PyPI `schemathesis` (the
#     version pinned below) in the venv target/schemathesis-venv: the contract fuzz
#     (tests/integration/fuzz.rs) runs it against the real server;
#   - PyPI `meshio` and `numpy` in the venv target/python-venv: the snapshot test reads the
#     .vtu series back through it;
#   - the Python client (clients/python, with its `plot` extra) and PyPI `httpx`, `pandas`,
#     `tqdm`, `matplotlib`, `pytest`, `setuptools`, and `nbformat`, `nbclient` and `ipykernel`
#     for the example notebook (the versions pinned in tools/python-client.sh) in the venv
#     target/client-venv: its tests run against the real server, target/debug/rheolab;
#   - Debian's `libmpich12` and LAMMPS (PyPI `lammps`, by tools/lammps-venv.sh into
#     ~/.cache/rheolab-lammps) unless RHEOLAB_LAMMPS names one: tests/integration/lammps_engine.rs
#     runs it.
# It works as root and as a user with sudo. A Rust toolchain (cargo) must be there already.
set -euo pipefail
cd "$(dirname "$0")/.."

if ! command -v cargo >/dev/null 2>&1; then
  echo "tools/test.sh: cargo not found: install a Rust toolchain (https://rustup.rs) first" >&2
  exit 1
fi

packages=()
compgen -G '/usr/lib/postgresql/*/bin/initdb' >/dev/null || packages+=(postgresql)
[ -x /usr/bin/chromium ] || packages+=(chromium)
command -v npm >/dev/null 2>&1 || packages+=(npm)
python3 -c 'import ensurepip, venv' >/dev/null 2>&1 || packages+=(python3-venv)
[ -e /usr/lib/x86_64-linux-gnu/libmpich.so.12 ] || packages+=(libmpich12)
if [ ${#packages[@]} -gt 0 ]; then
  sudo=()
  if [ "$(id -u)" != 0 ]; then
    if ! command -v sudo >/dev/null 2>&1; then
      echo "tools/test.sh: need ${packages[*]} and am neither root nor able to sudo" >&2
      exit 1
    fi
    sudo=(sudo)
  fi
  echo "tools/test.sh: installing Debian packages: ${packages[*]}" >&2
  "${sudo[@]}" apt-get update
  # env, not export: sudo does not pass the caller's environment on. The lock timeout waits
  # for another apt (a second engineer, unattended upgrades) instead of failing at once.
  "${sudo[@]}" env DEBIAN_FRONTEND=noninteractive \
    apt-get install -y -o DPkg::Lock::Timeout=600 "${packages[@]}"
fi

# npm records what it installed in node_modules/.package-lock.json: reinstall only when that
# is missing or older than the lock file.
dashboard=tests/dashboard
if [ ! -d "$dashboard/node_modules/playwright-core" ] ||
  [ "$dashboard/package-lock.json" -nt "$dashboard/node_modules/.package-lock.json" ]; then
  echo "tools/test.sh: npm ci in $dashboard" >&2
  PLAYWRIGHT_SKIP_BROWSER_DOWNLOAD=1 npm ci --prefix "$dashboard" --no-audit --no-fund
fi

# The contract fuzz's schemathesis, pinned; reinstalled when the venv lacks this version.
schemathesis=4.32.5
venv=target/schemathesis-venv
if [ "$("$venv/bin/st" --version 2>/dev/null)" != "st, version $schemathesis" ]; then
  echo "tools/test.sh: installing schemathesis $schemathesis in $venv" >&2
  python3 -m venv "$venv"
  "$venv/bin/pip" install --quiet --disable-pip-version-check "schemathesis==$schemathesis"
fi

# meshio (a VTK XML reader) and numpy, pinned, for the snapshot test (tests/integration/
# snapshots.rs reads the .vtu series back through it); reinstalled when the venv lacks them.
python_venv=target/python-venv
if ! "$python_venv/bin/python" -c 'import meshio, numpy; assert meshio.__version__ == "5.3.5"' 2>/dev/null; then
  echo "tools/test.sh: installing meshio in $python_venv" >&2
  python3 -m venv "$python_venv"
  "$python_venv/bin/pip" install --quiet --disable-pip-version-check "meshio==5.3.5" "numpy==2.2.6"
fi

# LAMMPS for the second-engine tests, where RHEOLAB_LAMMPS names none.
if [ -z "${RHEOLAB_LAMMPS:-}" ] && [ ! -x "$HOME/.cache/rheolab-lammps/lmp" ]; then
  echo "tools/test.sh: installing LAMMPS (tools/lammps-venv.sh)" >&2
  tools/lammps-venv.sh
fi

# With no arguments, and where cargo-nextest is installed (Rust machines here have it), the
# tests run under nextest, each in a process of its own, and the doc tests after them. In
# one `cargo test` process the tests share one rayon pool, and a pass waits for every thread
# of its pool (rayon::broadcast): a thread busy with another test's pass holds it up. The
# integration tests took 308 s under cargo test on 2 cores, and all the tests about 180 s
# under nextest (one machine, one day).
if [ $# -eq 0 ] && cargo nextest --version >/dev/null 2>&1; then
  cargo nextest run --no-fail-fast
  tools/python-client.sh
  exec cargo test --doc
fi
if [ $# -gt 0 ]; then
  exec cargo test "$@"
fi
cargo test
exec tools/python-client.sh
