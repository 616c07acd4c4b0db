"""The client against the real service (conftest.py starts it): sweeps and their tables,
runs and their events, a flow curve, datasets, a calibration, and the errors."""

import csv
import io
from collections.abc import Iterator

import httpx
import pandas as pd
import pytest
from cases import REPO, TOKEN, cell, water_between_plates

from rheolab_client import Lab, RheolabError, Sweep

# How long a test waits for a sweep or a calibration (s): the longest, the calibration's 10
# runs, takes about 20 s on 2 cores, so that only a hung server (or a machine six times
# slower) fails it.
WAIT_S = 120.0


@pytest.fixture(scope="module")
def lab(server) -> Iterator[Lab]:
    with Lab(server.url) as lab:
        yield lab


@pytest.fixture(scope="module")
def amplitude_sweep(lab: Lab) -> Sweep:
    """An amplitude sweep of the gel, waited for with its progress bar. At γ0 = 1 the cell
    goes unstable, so that the table has a row without moduli."""
    sweep = lab.submit_sweep(cell(periods=2, discard=1), axes={"drive.strain_amplitude": [0.01, 0.1, 1.0]}, name="gel")
    sweep.wait(timeout_s=WAIT_S)
    return sweep


def same(value, text: str) -> bool:
    """Whether a DataFrame's value is the one a CSV cell (or a JSON value, as text) writes:
    the same double, no tolerance, since both are parsed from the same shortest decimal;
    an empty cell (a JSON null) is NaN."""
    if text in ("", "None"):
        return bool(pd.isna(value))
    if text in ("true", "false", "True", "False"):
        return bool(value) == (text.lower() == "true")
    return float(value) == float(text)


def assert_frame_is(frame: pd.DataFrame, header: list[str], rows: list[list[str]]) -> None:
    assert list(frame.columns) == header
    assert len(frame) == len(rows)
    for i, row in enumerate(rows):
        for column, text in zip(header, row, strict=True):
            assert same(frame[column].iloc[i], text), f"row {i}, {column}: {frame[column].iloc[i]!r} against {text!r}"


def test_a_sweeps_moduli_are_the_servers_csv_and_json(server, amplitude_sweep: Sweep):
    df = amplitude_sweep.moduli()
    assert {"gamma0 (-)", "omega (rad/s)", "G' (Pa)", "G'' (Pa)", "|eta*| (Pa s)"} <= set(df.columns)
    assert df["run_id"].tolist() == amplitude_sweep.runs
    url = f"{server.url}/api/v1/sweeps/{amplitude_sweep.id}/moduli"
    header, *rows = list(csv.reader(io.StringIO(httpx.get(url, params={"format": "csv"}).text)))
    assert_frame_is(df, header, rows)
    # The JSON rows carry the same fields in the CSV's order (the server writes the same rows).
    table = httpx.get(url).json()["moduli"]
    assert_frame_is(df, header, [[str(v) for v in row.values()] for row in table])
    assert df["G' (Pa)"].notna().sum() >= 2, "the two small strains give moduli"


def test_a_sweep_shows_its_state_tables_and_figures(lab: Lab, amplitude_sweep: Sweep):
    shown = amplitude_sweep.show()
    assert shown["state"] == "completed" and sum(shown["counts"].values()) == 3
    assert shown["axes"] == {"drive.strain_amplitude": [0.01, 0.1, 1.0]} and shown["name"] == "gel"
    assert amplitude_sweep.id in [s["id"] for s in lab.sweeps()]
    # The same sweep by its id, as another session would name it.
    again = lab.sweep(amplitude_sweep.id)
    pd.testing.assert_frame_equal(again.moduli(), amplitude_sweep.moduli())
    points = again.phase_map(x="drive.strain_amplitude", y="fluid.modulus")
    assert points["x"].tolist() == [0.01, 0.1, 1.0] and set(points["y"]) == {1.0}
    assert points["run_id"].tolist() == amplitude_sweep.runs
    for name in ("moduli", "convergence", "laos"):
        assert again.figure(name).startswith("<svg"), name
    assert again.figure("phase-map", x="drive.strain_amplitude", y="fluid.modulus").startswith("<svg")
    fit = again.fit("kelvin_voigt")
    assert fit["model"] == "kelvin_voigt" and {p["unit"] for p in fit["parameters"]} <= {"Pa", "Pa s"}
    with pytest.raises(RheolabError) as ended:
        again.cancel()
    assert ended.value.status == 409


def test_a_run_of_the_sweep_serves_its_row_figures_and_filters(lab: Lab, amplitude_sweep: Sweep):
    first = lab.run(amplitude_sweep.runs[0])
    shown = first.show()
    assert shown["state"] == "completed" and shown["sweep_id"] == amplitude_sweep.id
    assert shown["report"]["result"]["strain_amplitude"] == 0.01
    pd.testing.assert_frame_equal(first.moduli(), amplitude_sweep.moduli().iloc[[0]].reset_index(drop=True))
    names = first.figures()
    assert "stress" in names
    assert all(first.figure(name).startswith("<svg") for name in names)
    # Its summary, as the run page shows it: the scene's numbers with their units.
    facts = first.summary().set_index("name")
    assert facts.loc["G′ apparent", "unit"] == "Pa" and facts.loc["G′ apparent", "value"] > 0
    assert facts.loc["steady state", "text"]
    # An oscillatory run has no energy series nor velocity profile: empty tables, their columns named.
    assert first.energy().empty and list(first.energy().columns)[0] == "t"
    assert first.profile().empty and list(first.profile().columns)[0] == "r"
    larger = lab.runs(sweep=amplitude_sweep.id, minimum={"drive.strain_amplitude": 0.05})
    assert sorted(r["id"] for r in larger) == amplitude_sweep.runs[1:]
    assert [r["id"] for r in lab.runs(sweep=amplitude_sweep.id, maximum={"drive.strain_amplitude": 0.05})] == [
        first.id
    ]
    with pytest.raises(RheolabError) as ended:
        first.cancel()
    assert ended.value.status == 409


def test_an_experiment_streams_its_events_until_it_ends(lab: Lab):
    spec = cell(periods=1)
    spec["drive"]["strain_amplitude"] = 0.02
    assert lab.check(spec)["dt"] > 0
    run = lab.submit_experiment(spec)
    assert run.submitted["state"] in ("queued", "running", "completed")
    events = list(run.events())
    assert [e["event"] for e in events[:-1]] == ["progress"] * (len(events) - 1)
    assert events[-1]["event"] == "end" and events[-1]["state"] == "completed"
    fractions = [e["progress"] for e in events]
    assert fractions == sorted(fractions) and fractions[-1] == 1.0
    assert run.wait()["state"] == "completed" and run.report()["status"] == "completed"
    # The same spec again is that run, from the store.
    again = lab.submit_experiment(spec)
    assert (again.id, again.submitted["cached"]) == (run.id, True)


def test_a_cancelled_sweep_ends_with_its_runs_cancelled(lab: Lab):
    # Eight periods a point, so that the cancel finds its runs queued or running.
    sweep = lab.submit_sweep(cell(periods=8), axes={"drive.angular_frequency": [10.0, 11.0, 12.0, 13.0]})
    assert sweep.cancel()["cancel_requested"] >= 1
    done = sweep.wait(timeout_s=WAIT_S)
    assert done["counts"].get("cancelled", 0) >= 1, done["counts"]


def test_a_shear_rate_sweep_gives_its_flow_curve_with_fits(server, lab: Lab):
    sweep = lab.submit_sweep(water_between_plates(), axes={"drive.shear_rate": [0.2, 0.4]})
    sweep.wait(timeout_s=WAIT_S)
    curve = lab.sweep(sweep.id).flow_curve()
    url = f"{server.url}/api/v1/sweeps/{sweep.id}/flow-curve"
    header, *rows = list(csv.reader(io.StringIO(httpx.get(url, params={"format": "csv"}).text)))
    assert_frame_is(curve.points, header, rows)
    assert {"shear_rate (1/s)", "stress (Pa)", "viscosity (Pa s)"} <= set(curve.points.columns)
    newtonian = next(f for f in curve.fits if f["model"] == "newtonian")
    mu = newtonian["parameters"][0]
    assert (mu["name"], mu["unit"]) == ("mu", "Pa s") and mu["se"] > 0
    # Two points fit the Newtonian law (one parameter) only: the others need more.
    assert [f["model"] for f in curve.fits] == ["newtonian"]
    assert {u["model"] for u in curve.unfitted} == {"bingham", "herschel_bulkley", "carreau"}
    assert set(curve.same_material) == {"cox_merz", "pipe_yield"}
    assert sweep.figure("flow-curve").startswith("<svg")


def test_a_dataset_uploads_from_a_csv_path(lab: Lab):
    path = REPO / "cases" / "calibration" / "gel_trios.tsv"
    dataset = lab.upload_dataset(path)
    shown = dataset.show()
    assert shown["name"] == "gel_trios"
    points = dataset.points()
    # The file's rows (cases/calibration/gel_trios.tsv), its strain of 5 % as a fraction.
    assert points["omega"].tolist() == [8.0, 16.0, 32.0]
    assert points["g_storage"].tolist() == [0.99235, 0.99324, 0.97249]
    assert points["g_loss"].tolist() == [0.40618, 0.79247, 1.5898]
    # % to a fraction is one floating-point operation: within a few ulps of 0.05.
    assert points["gamma0"].tolist() == pytest.approx([0.05] * 3, rel=1e-15)
    assert dataset.id in [d["id"] for d in lab.datasets()]


def test_a_calibration_recovers_a_table_uploaded_from_a_dataframe(lab: Lab):
    # The measured table: rheolab's own moduli of the gel (G = 1 Pa, μ = 0.05 Pa s) at two ω.
    measured = lab.submit_sweep(cell(), axes={"drive.angular_frequency": [16.0, 32.0]}, name="the measured gel")
    measured.wait(timeout_s=WAIT_S)
    table = measured.moduli()
    dataset = lab.upload_dataset(table, name="made by rheolab")
    points = dataset.points()
    assert points["omega"].tolist() == table["omega (rad/s)"].tolist()
    assert points["g_storage"].tolist() == table["G' (Pa)"].tolist()
    assert points["g_loss"].tolist() == table["G'' (Pa)"].tolist()
    # From a material a factor 2 off each way, on the least budget of two parameters: a first
    # simplex of 3 evaluations and a Jacobian of 2, each a sweep of the table's 2 points.
    calibration = lab.submit_calibration(dataset.id, cell(2.0, 0.025), budget=10, name="gel")
    done = calibration.wait(timeout_s=WAIT_S)
    assert done["state"] == "completed", done
    assert done["progress"] == 1.0 and len(done["sweeps"]) == 5
    result = done["result"]
    assert (result["evaluations"], result["runs"]) == (5, 10)
    assert [p["path"] for p in result["parameters"]] == ["fluid.modulus", "fluid.viscosity.mu"]
    assert all(p["standard_error"] is not None for p in result["parameters"]), result["parameters"]
    assert lab.sweep(done["sweeps"][0]).show()["name"] == "gel: evaluation 1"
    assert calibration.id in [c["id"] for c in lab.calibrations()]
    with pytest.raises(RheolabError) as ended:
        calibration.cancel()
    assert ended.value.status == 409
    # Another base, nothing of it in the store: the cancel finds it running.
    running = lab.submit_calibration(dataset.id, cell(3.0, 0.03), budget=10, name="cancelled")
    assert running.cancel()["id"] == running.id
    assert running.wait(timeout_s=WAIT_S)["state"] == "cancelled"


def test_a_bad_request_is_a_422_naming_its_field(lab: Lab):
    spec = cell()
    spec["drive"]["strain_amplitude"] = -1.0
    with pytest.raises(RheolabError) as bad:
        lab.check(spec)
    assert (bad.value.status, bad.value.field) == (422, "drive.strain_amplitude")
    assert bad.value.problem["value"] == "-1" and "drive.strain_amplitude" in str(bad.value)
    with pytest.raises(RheolabError) as bad:
        lab.submit_calibration(1, cell(), budget=2)
    assert (bad.value.status, bad.value.field) == (422, "budget")
    upside_down = pd.DataFrame({"omega (rad/s)": [1.0], "G' (Pa)": [-2.0], "G'' (Pa)": [3.0]})
    with pytest.raises(RheolabError) as bad:
        lab.upload_dataset(upside_down, name="negative")
    assert bad.value.status == 422 and "row 2" in bad.value.field
    with pytest.raises(RheolabError) as missing:
        lab.sweep(999_999).show()
    assert missing.value.status == 404


def test_a_write_without_the_servers_token_is_a_401(token_server):
    spec = cell()
    for token in (None, "not-the-token"):
        with Lab(token_server.url, token=token) as lab:
            with pytest.raises(RheolabError) as refused:
                lab.check(spec)
            assert refused.value.status == 401
            assert "Bearer" in refused.value.detail
            # Reads stay open.
            assert lab.health()["status"] == "ok"
    with Lab(token_server.url, token=TOKEN) as lab:
        assert lab.check(spec)["dt"] > 0


def test_the_service_shows_its_health_contract_and_paper(lab: Lab):
    health = lab.health()
    assert health["status"] == "ok" and health["workers"] == 2
    assert "/api/v1/sweeps" in lab.openapi()["paths"]
    catalogue = lab.paper()
    assert catalogue["doc"] == "docs/paper.md" and catalogue["cases"] and catalogue["rows"]
