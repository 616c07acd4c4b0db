"""What of the service's contract (``api/openapi.json``) this client uses.

``tests/test_contract.py`` checks both tables against the document, so that the client
cannot drift from the server: every operation of the document has its method here and every
entry here is an operation of the document (and the method named makes that request); every
field named in ``FIELDS_READ`` or ``ROW_COLUMNS`` is a property of its schema, and every key
the client reads from an answer is named in ``FIELDS_READ``.
"""

# Each operation of the contract, (method, path), and the client method that makes it.
OPERATIONS: dict[tuple[str, str], str] = {
    ("GET", "/api/v1/health"): "Lab.health",
    ("GET", "/api/v1/openapi.json"): "Lab.openapi",
    ("GET", "/api/v1/paper"): "Lab.paper",
    ("POST", "/api/v1/check"): "Lab.check",
    ("POST", "/api/v1/experiments"): "Lab.submit_experiment",
    ("GET", "/api/v1/runs"): "Lab.runs",
    ("GET", "/api/v1/runs/{id}"): "Run.show",
    ("POST", "/api/v1/runs/{id}/cancel"): "Run.cancel",
    ("GET", "/api/v1/runs/{id}/events"): "Run.events",
    ("GET", "/api/v1/runs/{id}/moduli"): "Run.moduli",
    ("GET", "/api/v1/runs/{id}/summary"): "Run.summary",
    ("GET", "/api/v1/runs/{id}/energy"): "Run.energy",
    ("GET", "/api/v1/runs/{id}/profile"): "Run.profile",
    ("GET", "/api/v1/runs/{id}/plots"): "Run.figures",
    ("GET", "/api/v1/runs/{id}/plots/{name}"): "Run.figure",
    ("GET", "/api/v1/sweeps"): "Lab.sweeps",
    ("POST", "/api/v1/sweeps"): "Lab.submit_sweep",
    ("GET", "/api/v1/sweeps/{id}"): "Sweep.show",
    ("POST", "/api/v1/sweeps/{id}/cancel"): "Sweep.cancel",
    ("GET", "/api/v1/sweeps/{id}/moduli"): "Sweep.moduli",
    ("GET", "/api/v1/sweeps/{id}/fit"): "Sweep.fit",
    ("GET", "/api/v1/sweeps/{id}/flow-curve"): "Sweep.flow_curve",
    ("GET", "/api/v1/sweeps/{id}/phase-map"): "Sweep.phase_map",
    ("GET", "/api/v1/sweeps/{id}/plots/{name}"): "Sweep.figure",
    ("GET", "/api/v1/datasets"): "Lab.datasets",
    ("POST", "/api/v1/datasets"): "Lab.upload_dataset",
    ("GET", "/api/v1/datasets/{id}"): "Dataset.show",
    ("GET", "/api/v1/calibrations"): "Lab.calibrations",
    ("POST", "/api/v1/calibrations"): "Lab.submit_calibration",
    ("GET", "/api/v1/calibrations/{id}"): "Calibration.show",
    ("POST", "/api/v1/calibrations/{id}/cancel"): "Calibration.cancel",
}

# The fields the client reads from answers, by the schema (in ``components.schemas``) that
# declares them. A run's server-sent events carry RunRow's own fields (`id`, `state`,
# `progress`, `eta_s`: see `GET /runs/{id}/events`), so they are read as RunRow's.
FIELDS_READ: dict[str, frozenset[str]] = {
    "Problem": frozenset({"status", "field", "detail"}),
    "Submitted": frozenset({"id"}),
    "SweepCreated": frozenset({"id", "runs"}),
    "Summary": frozenset({"state", "progress", "runs", "counts", "eta_s"}),
    "RunSummary": frozenset({"facts"}),
    "RunRow": frozenset({"state", "progress", "eta_s", "report"}),
    "RunPage": frozenset({"runs"}),
    "SweepPage": frozenset({"sweeps"}),
    "PlotNames": frozenset({"plots"}),
    "PhaseMap": frozenset({"points"}),
    "EnergyTable": frozenset({"energy"}),
    "ProfileTable": frozenset({"profile"}),
    "FlowCurve": frozenset({"fits", "same_material"}),
    "Fits": frozenset({"fits", "unfitted"}),
    "DatasetCreated": frozenset({"id"}),
    "DatasetPage": frozenset({"datasets"}),
    "Dataset": frozenset({"points"}),
    "CalibrationCreated": frozenset({"id"}),
    "CalibrationPage": frozenset({"calibrations"}),
    "CalibrationBody": frozenset({"state", "progress"}),
}

# The columns of the tables the client makes of an answer's JSON rows, by the schema of a
# row, in the order the schema's descriptions list them.
ROW_COLUMNS: dict[str, tuple[str, ...]] = {
    "EnergySample": ("t", "kinetic", "gravitational", "internal", "elastic", "total"),
    "ProfileBin": ("r", "u", "u_std", "n"),
    "MapPointBody": ("run_id", "x", "y", "color", "state"),
    "Measured": ("omega", "gamma0", "g_storage", "g_loss"),
}
