"""Reads a run's VTU snapshots back through meshio (a real VTK XML reader) as the time series
their .pvd collection names, and checks every field against the legacy ASCII snapshots of the
same run: positions, velocity, density, kind and timeline equal to the last bit (both are
written from the same system, the legacy numbers shortest-round-trip), the pressure the Tait
equation's of the density, the internal energy finite, the times those of the legacy headers.

    python read.py VTU_DIR LEGACY_DIR RHO0 C

Prints one JSON line: frames, particles, bytes a particle a frame of each format."""

import json
import math
import os
import sys
import xml.etree.ElementTree as ET

import meshio
import numpy as np


def legacy(path):
    """Time (s) and arrays of a legacy POLYDATA snapshot as rheolab writes it."""
    lines = open(path).read().split("\n")
    t = float(lines[1].split("t = ")[1].split()[0])
    out, k = {"t": t}, 0
    while k < len(lines):
        words = lines[k].split()
        if words[:1] == ["POINTS"]:
            n = int(words[1])
            out["points"] = np.array([[float(x) for x in l.split()] for l in lines[k + 1 : k + 1 + n]])
            k += n
        elif words[:1] == ["VECTORS"]:
            out[words[1]] = np.array([[float(x) for x in l.split()] for l in lines[k + 1 : k + 1 + n]])
            k += n
        elif words[:1] == ["SCALARS"]:
            out[words[1]] = np.array([float(l) for l in lines[k + 2 : k + 2 + n]])
            k += n + 1
        k += 1
    return out


vtu_dir, legacy_dir, rho0, c = sys.argv[1], sys.argv[2], float(sys.argv[3]), float(sys.argv[4])
series = ET.parse(os.path.join(vtu_dir, "snapshots.pvd")).getroot().find("Collection")
frames = [(float(d.get("timestep")), d.get("file")) for d in series.findall("DataSet")]
assert frames, "no frame in the series"
assert all(a[0] < b[0] for a, b in zip(frames, frames[1:])), "times not increasing"
b = c * c * rho0 / 7.0
for k, (t, name) in enumerate(frames):
    grid = meshio.read(os.path.join(vtu_dir, name))
    old = legacy(os.path.join(legacy_dir, f"snapshot_{k:05d}.vtk"))
    assert t == old["t"], (name, t, old["t"])
    d = grid.point_data
    assert np.array_equal(grid.points, old["points"]), name
    assert np.array_equal(d["velocity"], old["velocity"]), name
    for field in ["density", "kind", "timeline"]:
        assert np.array_equal(d[field].ravel().astype(float), old[field]), (name, field)
    rho = d["density"].ravel()
    # Tait, p = B((ρ/ρ0)^7 − 1): numpy's power and rheolab's powi round differently, by
    # a few ulps of (ρ/ρ0)^7, which near ρ0 is a few ulps of B.
    assert np.allclose(d["pressure"].ravel(), b * ((rho / rho0) ** 7 - 1.0), rtol=0, atol=1e-12 * b), name
    assert np.isfinite(d["internal_energy"]).all(), name
    assert [cells.type for cells in grid.cells] == ["vertex"] and len(grid.cells[0].data) == len(rho), name
n = len(meshio.read(os.path.join(vtu_dir, frames[0][1])).points)
size = lambda d, ext: sum(os.path.getsize(os.path.join(d, f)) for f in os.listdir(d) if f.endswith(ext))
print(json.dumps({
    "frames": len(frames),
    "particles": n,
    "vtu_bytes_per_particle_frame": size(vtu_dir, ".vtu") / (n * len(frames)),
    "legacy_bytes_per_particle_frame": size(legacy_dir, ".vtk") / (n * len(frames)),
}))
