"""The specs the tests submit: small, so that a run takes a second or two on one core."""

from pathlib import Path

REPO = Path(__file__).resolve().parents[3]
# The token of the server that needs one (conftest's `token_server`).
TOKEN = "a-token-for-the-tests"


def cell(modulus: float = 1.0, mu: float = 0.05, periods: int = 1, discard: int = 0) -> dict:
    """An oscillatory cell of 288 particles, 4 lattice cells across a 1 mm gap, of a gel of
    elastic modulus `modulus` (Pa) and Morris viscosity `mu` (Pa s), at γ0 = 0.05 (–) and
    ω = 16 rad/s for `periods` periods, the first `discard` of them not fitted: the cell of
    tests/integration/calibrate.rs, whose gap loading ρωH²/μ stays below 0.7, where the
    inertia correction has a unique answer."""
    return {
        "scene": "oscillatory_shear",
        "fluid": {"rho0": 1000.0, "c": 0.1, "viscosity": {"model": "morris", "mu": mu}, "modulus": modulus},
        "lattice": {"kind": "fcc", "dl": 2.5e-4},
        "geometry": {"gap": 1e-3, "length_x": 7.5e-4, "length_z": 7.5e-4},
        "drive": {"strain_amplitude": 0.05, "angular_frequency": 16.0, "periods": periods, "discard_periods": discard},
    }


def water_between_plates() -> dict:
    """cases/steady_shear_newtonian.json (water, μ = 1e-3 Pa s, 288 particles) for 2 s:
    two diffusion times H²/ν, past the Newtonian start-up (0.7 of one)."""
    return {
        "scene": "steady_shear",
        "fluid": {"rho0": 1000.0, "c": 0.01, "viscosity": {"model": "morris", "mu": 1e-3}, "eps_cs": 0.0},
        "lattice": {"kind": "fcc", "dl": 2.5e-4},
        "geometry": {"gap": 1e-3, "length_x": 7.5e-4, "length_z": 7.5e-4},
        "drive": {"shear_rate": 0.5},
        "run": {"t_end": 2.0},
    }
