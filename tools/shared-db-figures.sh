#!/usr/bin/env bash
# The figures of the shared-database mode on this machine: the wall time of an 8-point sweep
# drained by one and by two `rheolab worker` processes (one thread each), and the time after
# which a SIGKILLed worker's run is taken over by another (default lease, 10 s).
# Needs Debian's PostgreSQL (`apt-get install -y postgresql`), curl, and a built binary:
#   cargo build --release && tools/shared-db-figures.sh        (RHEOLAB=path picks another binary)
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${RHEOLAB:-target/release/rheolab}
pgbin=$(ls -d /usr/lib/postgresql/*/bin | sort -V | tail -n 1)
dir=$(mktemp -d)
as_pg() { if [ "$(id -u)" = 0 ]; then runuser -u postgres -- "$@"; else "$@"; fi; }
[ "$(id -u)" = 0 ] && chown postgres: "$dir"
port=$((20000 + RANDOM % 20000))
pids=()
cleanup() {
  # SIGTERM: a worker gives its run back before the database goes.
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  wait "${pids[@]}" 2>/dev/null || true
  as_pg "$pgbin/pg_ctl" -D "$dir/data" -m immediate stop >/dev/null 2>&1 || true
  rm -rf "$dir"
}
trap cleanup EXIT
as_pg "$pgbin/initdb" -D "$dir/data" -U postgres -A trust --no-sync >/dev/null
as_pg "$pgbin/pg_ctl" -D "$dir/data" -l "$dir/log" -w \
  -o "-p $port -k $dir -c listen_addresses=127.0.0.1 -c fsync=off" start >/dev/null
as_pg "$pgbin/createdb" -h 127.0.0.1 -p "$port" -U postgres figures
db="postgres://postgres@127.0.0.1:$port/figures"

"$bin" serve --db "$db" --workers 0 --addr 127.0.0.1:0 >"$dir/serve.out" 2>"$dir/serve.err" &
pids+=($!)
until grep -q listening "$dir/serve.out" 2>/dev/null; do sleep 0.1; done
api=$(sed -n 's/^listening on //p' "$dir/serve.out")/api/v1

spec() { # periods strain
  echo '{"scene": "oscillatory_shear", "fluid": {"rho0": 1000.0, "c": 0.1, "viscosity": {"model": "morris", "mu": 1e-3},
  "eps_cs": 1e-15}, "lattice": {"kind": "fcc", "dl": 2.5e-4}, "geometry": {"gap": 1e-3, "length_x": 7.5e-4,
  "length_z": 7.5e-4}, "drive": {"strain_amplitude": '"$2"', "angular_frequency": 8.0, "periods": '"$1"',
  "discard_periods": 1}}'
}
post() { curl -sf -X POST "$api$1" -H 'Content-Type: application/json' -d "$2"; }
field() { grep -o "\"$1\":[^,}]*" | head -n 1 | cut -d: -f2 | tr -d '"'; }

for n in 1 2; do
  post /sweeps "{\"base\": $(spec 4 0.01), \"axes\": {\"drive.strain_amplitude\":
    [0.0$n, 0.02$n, 0.03$n, 0.04$n, 0.05$n, 0.06$n, 0.07$n, 0.08$n]}}" >/dev/null
  start=$(date +%s.%N)
  workers=()
  for _ in $(seq "$n"); do
    "$bin" worker --db "$db" --threads 1 --until-empty >/dev/null 2>>"$dir/workers.log" &
    workers+=($!)
  done
  wait "${workers[@]}"
  echo "8-point sweep, $n worker process(es) of 1 thread: $(echo "$(date +%s.%N) - $start" | bc) s"
done

id=$(post /experiments "$(spec 40 0.05)" | field id)
"$bin" worker --db "$db" --threads 1 >/dev/null 2>"$dir/first.log" &
first=$!
pids+=($first)
until [ "$(curl -sf "$api/runs/$id" | field state)" = running ]; do sleep 0.1; done
sleep 1
"$bin" worker --db "$db" --threads 1 >/dev/null 2>"$dir/second.log" &
pids+=($!)
kill -9 "$first"
killed=$(date +%s.%N)
wait "$first" 2>/dev/null || true
until [ "$(curl -sf "$api/runs/$id" | field attempts)" = 2 ]; do sleep 0.05; done
echo "run of a SIGKILLed worker taken over after $(echo "$(date +%s.%N) - $killed" | bc) s (lease 10 s)"
