#!/usr/bin/env python3
"""A bounded loopback load on GET /api/v1/runs/{id} while the solver pool is busy.

Starts `rheolab serve` (release build) on a temp SQLite file with one worker, queues a long
oscillatory run so the pool is busy, then sends N requests from T threads on keep-alive
connections and prints requests/s and latency percentiles.
Usage: cargo build --release && tools/get-load.py [--requests 4000] [--threads 4]
"""
import argparse, http.client, json, os, subprocess, sys, tempfile, threading, time

parser = argparse.ArgumentParser()
parser.add_argument("--requests", type=int, default=4000)
parser.add_argument("--threads", type=int, default=4)
parser.add_argument("--bin", default=os.path.join(os.path.dirname(__file__), "..", "target", "release", "rheolab"))
args = parser.parse_args()

spec = {
    "scene": "oscillatory_shear",
    "fluid": {"rho0": 1000.0, "c": 0.1, "viscosity": {"model": "morris", "mu": 1e-3}, "eps_cs": 1e-15},
    "lattice": {"kind": "fcc", "dl": 2.5e-4},
    "geometry": {"gap": 1e-3, "length_x": 7.5e-4, "length_z": 7.5e-4},
    "drive": {"strain_amplitude": 0.05, "angular_frequency": 8.0, "periods": 400, "discard_periods": 1},
}
with tempfile.TemporaryDirectory() as tmp:
    server = subprocess.Popen([args.bin, "serve", "--db", os.path.join(tmp, "load.db"), "--addr", "127.0.0.1:0",
                               "--workers", "1", "--threads", "1"], stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    try:
        host, port = server.stdout.readline().strip().removeprefix("listening on http://").split(":")
        c = http.client.HTTPConnection(host, int(port))
        c.request("POST", "/api/v1/experiments", json.dumps(spec), {"Content-Type": "application/json"})
        run = json.loads(c.getresponse().read())["id"]
        while True:
            c.request("GET", f"/api/v1/runs/{run}")
            if json.loads(c.getresponse().read())["state"] == "running":
                break
            time.sleep(0.1)
        latencies, lock = [], threading.Lock()

        def load(n):
            conn, mine = http.client.HTTPConnection(host, int(port)), []
            for _ in range(n):
                t0 = time.perf_counter()
                conn.request("GET", f"/api/v1/runs/{run}")
                r = conn.getresponse()
                r.read()
                assert r.status == 200
                mine.append(time.perf_counter() - t0)
            with lock:
                latencies.extend(mine)

        threads = [threading.Thread(target=load, args=(args.requests // args.threads,)) for _ in range(args.threads)]
        start = time.perf_counter()
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        elapsed = time.perf_counter() - start
        c.request("GET", f"/api/v1/runs/{run}")
        state = json.loads(c.getresponse().read())["state"]
        latencies.sort()
        pct = lambda p: 1e3 * latencies[min(len(latencies) - 1, int(p * len(latencies)))]
        print(f"{len(latencies)} requests from {args.threads} threads in {elapsed:.2f} s: {len(latencies) / elapsed:.0f} req/s, "
              f"p50 {pct(0.5):.2f} ms, p99 {pct(0.99):.2f} ms; the run was {state} throughout")
    finally:
        server.kill()
        server.wait()
