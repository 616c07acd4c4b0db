#!/usr/bin/env python3
"""Runs the linear stability analysis's validation sweep and prints its table (docs/stability.md).

Usage: tools/stability-sweep.py [SWEEP] [--rheolab BIN] [--jobs N] [--only SUBSTRING]

For each case of SWEEP (default cases/stability/sweep.json): the pre-flight's prediction
(`rheolab check --json`), then the run (`rheolab run --json`) to ten times the predicted break-up
(at most MAX_RUN seconds of simulated time) or, where the analysis says stable, to MAX_RUN, at the
case's run.dt or else the smallest time-step limit (not the stable dt the pre-flight would pick). A row
agrees where the run broke within a factor of 2 of the prediction, or held where it was
predicted to hold (or to break after the run's end).
"""

import argparse
import copy
import json
import math
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor

# Simulated seconds a run goes at most: twice the latest predicted break-up that is not ten times
# beyond it (2.8 s), so that a prediction within a factor of 2 is tested.
MAX_RUN = 6.0


def put(spec, dotted, value):
    keys = dotted.split(".")
    node = spec
    for k in keys[:-1]:
        node = node.setdefault(k, {})
    node[keys[-1]] = value


def build(sweep, case):
    spec = copy.deepcopy(sweep["base"])
    sets = dict(case["set"])
    scene = sets.pop("scene", None)
    if scene:
        spec["scene"] = scene
        spec.update(copy.deepcopy(sweep[scene]))
    for k, v in sets.items():
        put(spec, k, v)
    return spec


def rheolab(binary, verb, spec):
    with tempfile.NamedTemporaryFile("w", suffix=".json", delete=False) as f:
        json.dump(spec, f)
    out = subprocess.run([binary, verb, "--json", f.name], capture_output=True, text=True)
    if out.returncode != 0:
        raise RuntimeError(out.stderr.strip().splitlines()[0] if out.stderr else "failed")
    return json.loads(out.stdout)


def set_length(spec, seconds):
    if spec["scene"] == "oscillatory_shear":
        period = 2 * math.pi / spec["drive"]["angular_frequency"]
        spec["drive"]["periods"] = max(1, math.ceil(seconds / period))
        spec["drive"]["discard_periods"] = 0
    else:
        spec.setdefault("run", {})["t_end"] = seconds


def one(binary, sweep, case):
    spec = build(sweep, case)
    set_length(spec, MAX_RUN)
    # The sweep tests the analysis at the time-step limits' dt (0.1 h/c and the others), not at
    # the stable dt the pre-flight picks where a spec gives none: the case's own run.dt or the
    # smallest limit.
    limits = rheolab(binary, "check", spec)["limits"]
    spec.setdefault("run", {}).setdefault("dt", min(t for name, t in limits.items() if name != "integrator"))
    s = rheolab(binary, "check", spec)["predicted"]["stability"]
    predicted = s["time_to_break"]
    set_length(spec, min(MAX_RUN, 10 * predicted) if predicted else MAX_RUN)
    report = rheolab(binary, "run", spec)
    unstable = report["stability"].get("unstable")
    measured = unstable["time_s"] if unstable and report["status"] == "unstable" else None
    ran = report["steps"] * report["stability"]["dt"]
    if measured is None:
        agrees = predicted is None or predicted > ran
    else:
        agrees = predicted is not None and 0.5 <= measured / predicted <= 2.0
    return {
        "name": case["name"],
        "mode": s["mode"],
        "growth_rate": s["growth_rate"],
        "predicted": predicted,
        "measured": measured,
        "ran": ran,
        "agrees": agrees,
        "wall_s": report["wall_time_s"],
    }


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("sweep", nargs="?", default="cases/stability/sweep.json")
    ap.add_argument("--rheolab", default="target/release/rheolab")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--only", default="")
    a = ap.parse_args()
    sweep = json.load(open(a.sweep))
    cases = [c for c in sweep["cases"] if a.only in c["name"]]
    with ThreadPoolExecutor(a.jobs) as pool:
        rows = list(pool.map(lambda c: one(a.rheolab, sweep, c), cases))
    fmt = lambda t: "—" if t is None else f"{t:.3g}"
    print("| case | mode | λ (1/s) | predicted break (s) | measured break (s) | ran (s) | agrees |")
    print("|---|---|---|---|---|---|---|")
    for r in rows:
        measured = fmt(r["measured"]) if r["measured"] is not None else "held"
        print(f"| {r['name']} | {r['mode']} | {r['growth_rate']:.3g} | {fmt(r['predicted'])} | {measured} | {r['ran']:.3g} | {'yes' if r['agrees'] else 'no'} |")
    agree = sum(r["agrees"] for r in rows)
    print(f"\n{agree} of {len(rows)} agree", file=sys.stderr)


if __name__ == "__main__":
    main()
