#!/usr/bin/env bash
# Soak: a sweep under repeated kill -9, then proof that nothing was lost or doubled.
#  - SQLite: `rheolab serve --workers 1` (the server runs the worker), killed -9 and restarted
#    KILLS times at random moments;
#  - PostgreSQL: a front end and two `rheolab worker` processes (lease 2 s), one of the three
#    killed -9 and restarted KILLS times;
#  - dedupe (SQLite): CONCURRENT identical sweeps and two identical calibrations submitted at
#    once, the server killed -9 and restarted CAL_KILLS times while the calibration runs.
# Then, through the API: every point of the sweep is one run, ended once as completed, with
# exactly one rheometer-table row (a second end would have written a second), and its report;
# for dedupe, the identical submissions share one sweep and one calibration, no spec is
# simulated twice (runs that are not copies of another's results, by spec hash), nothing is
# left queued, and the calibration completes. Prints the figures (with the requests made and
# the server's peak resident memory). Needs curl, python3, Debian's PostgreSQL for the second
# part, and a built binary:
#   cargo build --release && tools/soak.sh        (RHEOLAB=path picks another binary; KILLS=n,
#                                                  POINTS=n, CONCURRENT=n, CAL_KILLS=n;
#                                                  BACKENDS="sqlite dedupe" skips PostgreSQL)
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${RHEOLAB:-target/release/rheolab}
kills=${KILLS:-10}
points=${POINTS:-8}
backends=${BACKENDS:-"sqlite postgres dedupe"}
concurrent=${CONCURRENT:-10}
cal_kills=${CAL_KILLS:-3}
dir=$(mktemp -d)
pids=()
pg_stop=""
cleanup() {
  for p in "${pids[@]}"; do kill -9 "$p" 2>/dev/null || true; done
  wait 2>/dev/null || true
  [ -n "$pg_stop" ] && eval "$pg_stop" >/dev/null 2>&1 || true
  rm -rf "$dir"
}
trap cleanup EXIT

spec() {
  echo '{"scene": "oscillatory_shear", "fluid": {"rho0": 1000.0, "c": 0.1, "viscosity": {"model": "morris", "mu": 1e-3},
  "eps_cs": 1e-15}, "lattice": {"kind": "fcc", "dl": 2.5e-4}, "geometry": {"gap": 1e-3, "length_x": 7.5e-4,
  "length_z": 7.5e-4}, "drive": {"strain_amplitude": 0.01, "angular_frequency": 8.0, "periods": 4,
  "discard_periods": 1}}'
}
# The sweep's axis: POINTS strain amplitudes, fresh each time (no run is answered from the store).
axis() { python3 -c "import random; print([round(random.uniform(0.001, 0.5), 6) for _ in range($points)])"; }

# Starts `rheolab serve ARGS...` in the background; sets $server and $api.
start_server() {
  : >"$dir/serve.out"
  "$bin" serve --addr 127.0.0.1:0 --threads 1 "$@" >"$dir/serve.out" 2>>"$dir/serve.err" &
  server=$!
  pids+=("$server")
  until grep -q listening "$dir/serve.out" 2>/dev/null; do sleep 0.05; done
  api=$(sed -n 's/^listening on //p' "$dir/serve.out")/api/v1
  # The server's peak resident memory (kB), sampled until it dies.
  (while kb=$(sed -n 's/^VmHWM:[[:space:]]*\([0-9]*\) kB/\1/p' "/proc/$server/status" 2>/dev/null) && [ -n "$kb" ]; do
    echo "$kb" >>"$dir/rss"
    sleep 0.2
  done) &
}
# POSTs the JSON $2 to $api$1, counting the request; prints the answer's status and body.
post() {
  echo >>"$dir/requests"
  local out="$dir/answer.$BASHPID"
  local code
  code=$(curl -s -o "$out" -w '%{http_code}' -X POST "$api$1" -H 'Content-Type: application/json' -d "$2")
  echo "$code $(cat "$out")"
}
# The id in the answer of a line of post's output.
id_of() { cut -d' ' -f2- | python3 -c 'import json,sys; print(json.load(sys.stdin)["id"])'; }
start_worker() { # slot
  "$bin" worker --db "$db" --threads 1 --lease-s 2 >/dev/null 2>>"$dir/worker.err" &
  worker[$1]=$!
  pids+=("${worker[$1]}")
}
submit() {
  curl -sf -X POST "$api/sweeps" -H 'Content-Type: application/json' \
    -d "{\"base\": $(spec), \"axes\": {\"drive.strain_amplitude\": $(axis)}}" |
    python3 -c 'import json,sys; print(json.load(sys.stdin)["id"])'
}
# Kills the SQLite server -9 and starts it again, $1 times at random moments.
kill_server() {
  for _ in $(seq "$1"); do
    pause
    kill -9 "$server"
    wait "$server" 2>/dev/null || true
    start_server --db "$db" --workers 1
  done
}
pause() { sleep "$(python3 -c 'import random; print(round(random.uniform(0.5, 2.5), 2))')"; }
wait_done() { # sweep
  until curl -sf "$api/sweeps/$1" | python3 -c 'import json,sys; sys.exit(json.load(sys.stdin)["state"] != "completed")'; do
    sleep 0.5
  done
}

# Every point one run, ended once, with its results; prints the figures.
verify() { # label sweep kills started
  local label=$1 sweep=$2 killed=$3 started=$4
  python3 - "$api" "$sweep" "$points" "$label" "$killed" "$started" <<'EOF'
import json, sys, time, urllib.request
api, sweep, points, label, killed, started = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), sys.argv[4], sys.argv[5], float(sys.argv[6])
get = lambda path: json.load(urllib.request.urlopen(api + path))
runs = get(f"/runs?sweep={sweep}&limit=500")["runs"]
strains = [r["spec"]["drive"]["strain_amplitude"] for r in runs]
problems = []
if len(runs) != points: problems.append(f"{len(runs)} runs for {points} points")
if len(set(strains)) != len(strains): problems.append("a point has two runs")
attempts = 0
for r in runs:
    full = get(f"/runs/{r['id']}")
    attempts += full["attempts"]
    rows = get(f"/runs/{r['id']}/moduli")["moduli"]
    if full["state"] != "completed": problems.append(f"run {r['id']} {full['state']}: {full['error']}")
    if full["finished_ms"] is None or full["report"] is None: problems.append(f"run {r['id']} has no end or no report")
    if len(rows) != 1: problems.append(f"run {r['id']} has {len(rows)} table rows")
print(f"{label}: {killed} kill -9, {points} points, {len(runs)} runs, "
      f"{sum(1 for r in runs if r['state'] == 'completed')} completed, {attempts} claims in all, "
      f"{len(problems)} problems, {time.time() - started:.1f} s")
for p in problems: print("  " + p)
sys.exit(1 if problems else 0)
EOF
}

# A dataset the calibration matches: G′ and G″ (Pa) of G_el = 1 Pa, μ = 0.05 Pa s in the cell
# below at 16 and 32 rad/s (the calibration tests' table, rounded).
dataset='{"name": "soak gel", "csv": "omega (rad/s),G′ (Pa),G″ (Pa)\n16,0.9298,0.7964\n32,0.9370,1.5424\n"}'
cell() { # modulus (Pa) mu (Pa s)
  echo '{"scene": "oscillatory_shear", "fluid": {"rho0": 1000.0, "c": 0.1, "viscosity": {"model": "morris",
  "mu": '"$2"'}, "modulus": '"$1"'}, "lattice": {"kind": "fcc", "dl": 2.5e-4}, "geometry": {"gap": 1e-3,
  "length_x": 7.5e-4, "length_z": 7.5e-4}, "drive": {"strain_amplitude": 0.05, "angular_frequency": 16.0,
  "periods": 1, "discard_periods": 0}}'
}

# The dedupe phase's checks: one sweep and one calibration for the identical submissions, no
# spec simulated twice, nothing left queued or running, the calibration completed.
verify_dedupe() { # sweeps-answers calibrations-answers kills started
  python3 - "$api" "$1" "$2" "$3" "$4" "$dir/requests" "$dir/rss" <<'EOF'
import json, sys, time, urllib.request
api, sweeps, cals, killed, started, requests, rss = sys.argv[1:]
get = lambda path: json.load(urllib.request.urlopen(api + path))
ids = lambda f: {json.loads(line.split(" ", 1)[1])["id"] for line in open(f)}
problems = []
sweep_ids, cal_ids = ids(sweeps), ids(cals)
if len(sweep_ids) != 1: problems.append(f"identical sweeps made {len(sweep_ids)} sweeps: {sweep_ids}")
if len(cal_ids) != 1: problems.append(f"identical calibrations made {len(cal_ids)}: {cal_ids}")
cal = get(f"/calibrations/{min(cal_ids)}")
if cal["state"] != "completed": problems.append(f"calibration {cal['id']} {cal['state']}: {cal['error']}")
runs = get("/runs?limit=500")["runs"]
simulated = [r["spec_hash"] for r in runs if r["cached_from"] is None and r["state"] != "cancelled"]
twice = len(simulated) - len(set(simulated))
lost = [r["id"] for r in runs if r["state"] not in ("completed", "unstable")]
if twice: problems.append(f"{twice} specs simulated twice")
if lost: problems.append(f"runs not completed: {lost}")
peak = max((int(x) for x in open(rss).read().split()), default=0)
evaluations = cal["result"]["evaluations"] if cal["result"] else 0
print(f"dedupe (SQLite): {killed} kill -9 during the calibration, {len(open(requests).readlines())} submissions, "
      f"{len(runs)} runs, {len(simulated)} simulated, {len(lost)} lost, {twice} simulated twice, "
      f"calibration {cal['state']} after {evaluations} evaluations, peak server memory {peak / 1024:.0f} MB, "
      f"{len(problems)} problems, {time.time() - float(started):.1f} s")
for p in problems: print("  " + p)
sys.exit(1 if problems else 0)
EOF
}

status=0
for backend in $backends; do
  started=$(date +%s.%N)
  if [ "$backend" = sqlite ]; then
    db="$dir/soak.db"
    start_server --db "$db" --workers 1
    sweep=$(submit)
    kill_server "$kills"
    wait_done "$sweep"
    verify "SQLite, server and worker killed" "$sweep" "$kills" "$started" || status=1
    kill "$server"
    wait "$server" 2>/dev/null || true
  elif [ "$backend" = postgres ]; then
    pgbin=$(ls -d /usr/lib/postgresql/*/bin | sort -V | tail -n 1)
    as_pg() { if [ "$(id -u)" = 0 ]; then runuser -u postgres -- "$@"; else "$@"; fi; }
    mkdir -p "$dir/pg"
    [ "$(id -u)" = 0 ] && chown postgres: "$dir" "$dir/pg"
    port=$((20000 + RANDOM % 20000))
    as_pg "$pgbin/initdb" -D "$dir/pg/data" -U postgres -A trust --no-sync >/dev/null
    as_pg "$pgbin/pg_ctl" -D "$dir/pg/data" -l "$dir/pg/log" -w \
      -o "-p $port -k $dir/pg -c listen_addresses=127.0.0.1 -c fsync=off" start >/dev/null
    pg_stop="as_pg $pgbin/pg_ctl -D $dir/pg/data -m immediate stop"
    as_pg "$pgbin/createdb" -h 127.0.0.1 -p "$port" -U postgres soak
    db="postgres://postgres@127.0.0.1:$port/soak"
    start_server --db "$db" --workers 0
    declare -a worker
    start_worker 0
    start_worker 1
    sweep=$(submit)
    server_kills=0
    worker_kills=0
    for _ in $(seq "$kills"); do
      pause
      victim=$((RANDOM % 3))
      if [ "$victim" = 2 ]; then
        kill -9 "$server"
        wait "$server" 2>/dev/null || true
        start_server --db "$db" --workers 0
        server_kills=$((server_kills + 1))
      else
        kill -9 "${worker[$victim]}"
        wait "${worker[$victim]}" 2>/dev/null || true
        start_worker "$victim"
        worker_kills=$((worker_kills + 1))
      fi
    done
    wait_done "$sweep"
    verify "PostgreSQL, $server_kills server and $worker_kills worker kills" "$sweep" "$kills" "$started" || status=1
  else
    db="$dir/dedupe.db"
    : >"$dir/requests"
    : >"$dir/rss"
    : >"$dir/sweeps"
    : >"$dir/cals"
    start_server --db "$db" --workers 1
    sweep_body="{\"base\": $(spec), \"axes\": {\"drive.strain_amplitude\": $(axis)}}"
    posts=()
    for _ in $(seq "$concurrent"); do
      post /sweeps "$sweep_body" >>"$dir/sweeps" &
      posts+=($!)
    done
    wait "${posts[@]}"
    dataset_id=$(post /datasets "$dataset" | id_of)
    cal_body="{\"name\": \"soak\", \"dataset\": $dataset_id, \"base\": $(cell 2.0 0.025), \"budget\": 10}"
    posts=()
    for _ in 1 2; do
      post /calibrations "$cal_body" >>"$dir/cals" &
      posts+=($!)
    done
    wait "${posts[@]}"
    cal=$(head -n 1 "$dir/cals" | id_of)
    kill_server "$cal_kills"
    until curl -sf "$api/calibrations/$cal" | python3 -c 'import json,sys; sys.exit(json.load(sys.stdin)["state"] == "running")'; do
      sleep 0.5
    done
    wait_done "$(head -n 1 "$dir/sweeps" | id_of)"
    verify_dedupe "$dir/sweeps" "$dir/cals" "$cal_kills" "$started" || status=1
    kill "$server"
    wait "$server" 2>/dev/null || true
  fi
done
exit $status
