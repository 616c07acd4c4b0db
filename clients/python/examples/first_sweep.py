"""A first sweep: an amplitude sweep of a gel on a rheolab server, its moduli G′(γ0) and
G″(γ0) plotted to a PNG.

    pip install "./clients/python[plot]"
    rheolab serve &                                    # http://127.0.0.1:8080 by default
    python clients/python/examples/first_sweep.py moduli.png [--url URL]

first_sweep.ipynb beside it is the same in a notebook.

The server is `--url`, else the environment's RHEOLAB_URL, else http://127.0.0.1:8080; a
server started with `--token` takes it from RHEOLAB_TOKEN.
"""

import argparse
import os

import matplotlib

matplotlib.use("Agg")  # a file, no window: it runs where there is no display
import matplotlib.pyplot as plt

from rheolab_client import Lab

# A gel of elastic modulus 1 Pa and viscosity 0.05 Pa s (a dilute mucus) in an oscillatory
# cell of 288 particles across a 1 mm gap, at ω = 16 rad/s: two periods, the second fitted.
GEL = {
    "scene": "oscillatory_shear",
    "fluid": {"rho0": 1000.0, "c": 0.1, "viscosity": {"model": "morris", "mu": 0.05}, "modulus": 1.0},
    "lattice": {"kind": "fcc", "dl": 2.5e-4},
    "geometry": {"gap": 1e-3, "length_x": 7.5e-4, "length_z": 7.5e-4},
    "drive": {"strain_amplitude": 0.01, "angular_frequency": 16.0, "periods": 2, "discard_periods": 1},
}
# The strain amplitudes γ0 (–, a fraction: 0.01 is 1 %).
STRAINS = [0.01, 0.03, 0.1, 0.3]


def amplitude_sweep(lab: Lab):
    """Submits the gel's amplitude sweep to `lab`, waits for it with a progress bar, and
    returns its rheometer table (a DataFrame, the server's columns with their units)."""
    sweep = lab.submit_sweep(GEL, axes={"drive.strain_amplitude": STRAINS}, name="first sweep: a gel")
    print(f"sweep {sweep.id}: {lab.url}/sweep.html?id={sweep.id}")
    sweep.wait()
    return sweep.moduli()


def moduli_figure(moduli):
    """G′(γ0) and G″(γ0) of a rheometer table on log-log axes: a matplotlib Figure."""
    figure, axes = plt.subplots(figsize=(6, 4))
    axes.loglog(moduli["gamma0 (-)"], moduli["G' (Pa)"], "o-", label="G′ (storage)")
    axes.loglog(moduli["gamma0 (-)"], moduli["G'' (Pa)"], "s--", label="G″ (loss)")
    axes.set_xlabel("strain amplitude γ0 (–)")
    axes.set_ylabel("modulus (Pa)")
    axes.set_title(f"amplitude sweep of a gel at ω = {GEL['drive']['angular_frequency']:g} rad/s")
    axes.legend()
    figure.tight_layout()
    return figure


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("png", help="where to write the figure")
    parser.add_argument("--url", default=os.environ.get("RHEOLAB_URL", "http://127.0.0.1:8080"))
    args = parser.parse_args()

    with Lab(args.url, token=os.environ.get("RHEOLAB_TOKEN")) as lab:
        moduli = amplitude_sweep(lab)
    print(moduli[["gamma0 (-)", "G' (Pa)", "G'' (Pa)", "tan_delta (-)"]].to_string(index=False))
    moduli_figure(moduli).savefig(args.png, dpi=120)
    print(f"wrote {args.png}")


if __name__ == "__main__":
    main()
