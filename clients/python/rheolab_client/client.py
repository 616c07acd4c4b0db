"""The client: a `Lab` (one rheolab service) and handles on its sweeps, runs, datasets and
calibrations.

Units are the service's, SI throughout: a table's column names carry them as the server's
CSV does (``G' (Pa)``, ``omega (rad/s)``); a JSON answer is returned as the service sends it,
each field in the unit its description in ``api/openapi.json`` names.
"""

from __future__ import annotations

import io
import json
import os
import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any
from urllib.parse import quote

import httpx
import pandas as pd
from tqdm.auto import tqdm

from .contract import ROW_COLUMNS

# A spec (see the `Spec` schema): a JSON object, as a dict.
Spec = Mapping[str, Any]

class RheolabError(Exception):
    """An error answer of the service, with its problem+json (RFC 9457).

    ``status`` is the HTTP status, ``field`` the dotted spec field or query parameter at
    fault (None where the service names none), ``detail`` what went wrong in words, and
    ``problem`` the whole body (``value``, ``allowed``, ``errors`` … where given).
    """

    def __init__(self, problem: dict[str, Any]):
        self.problem = problem
        self.status: int = problem["status"]
        self.field: str | None = problem.get("field")
        self.detail: str = problem["detail"]
        where = f" (field {self.field})" if self.field else ""
        super().__init__(f"{self.status}: {self.detail}{where}")


def _problem(response: httpx.Response) -> dict[str, Any]:
    """The problem+json of an error answer; a body of another kind (a proxy's page) is
    wrapped in one."""
    try:
        body = response.json()
    except ValueError:
        body = None
    if isinstance(body, dict) and "status" in body and "detail" in body:
        return body
    return {"status": response.status_code, "title": response.reason_phrase, "detail": response.text}


def _query(params: Mapping[str, Any]) -> dict[str, str]:
    """Query parameters without the ones left out (None), booleans as the service spells
    them."""
    spelled = {True: "true", False: "false"}
    return {k: spelled[v] if isinstance(v, bool) else str(v) for k, v in params.items() if v is not None}


# pandas 3 parses each number of a CSV to the nearest double, the float the server wrote;
# pandas 2's default parser may be a bit off in the last place, its `round_trip` one is not
# (and pandas 3 deprecates the option).
_EXACT_FLOATS = {"float_precision": "round_trip"} if int(pd.__version__.split(".")[0]) < 3 else {}


def _table(text: str) -> pd.DataFrame:
    """A CSV answer as a DataFrame, its header as the column names, each number the float
    the server wrote."""
    return pd.read_csv(io.StringIO(text), **_EXACT_FLOATS)


def _server_sent_events(lines: Iterator[str]) -> Iterator[tuple[str, str]]:
    """(event, data) of a text/event-stream, an event ending at a blank line."""
    event, data = "message", []
    for line in lines:
        if not line:
            if data:
                yield event, "\n".join(data)
            event, data = "message", []
        elif not line.startswith(":"):
            key, _, value = line.partition(":")
            value = value.removeprefix(" ")
            if key == "event":
                event = value
            elif key == "data":
                data.append(value)


class _Bar:
    """A progress bar (tqdm) of a fraction done, from 0 to 1."""

    def __init__(self, label: str, show: bool):
        self._bar = tqdm(
            total=1.0,
            desc=label,
            disable=not show,
            bar_format="{desc}: {percentage:3.0f}%|{bar}| {elapsed}<{remaining}{postfix}",
        )

    def update(self, fraction: float | None, note: str) -> None:
        """Shows ``fraction`` done (0 to 1; None before the server knows) and ``note``."""
        self._bar.n = fraction or 0.0
        self._bar.set_postfix_str(note, refresh=False)
        self._bar.refresh()

    def close(self) -> None:
        self._bar.close()


def _wait(
    show: Callable[[], dict[str, Any]],
    ended: Callable[[dict[str, Any]], bool],
    note: Callable[[dict[str, Any]], str],
    bar: _Bar,
    poll_s: float,
    timeout_s: float | None,
) -> dict[str, Any]:
    """Polls ``show()`` every ``poll_s`` (s) until ``ended(answer)``, updating ``bar`` with
    the answer's ``progress`` and ``note(answer)``; TimeoutError after ``timeout_s`` (s)."""
    deadline = None if timeout_s is None else time.monotonic() + timeout_s
    try:
        while True:
            answer = show()
            bar.update(answer["progress"], note(answer))
            if ended(answer):
                return answer
            if deadline is not None and time.monotonic() > deadline:
                raise TimeoutError(f"not ended after {timeout_s} s: {answer}")
            time.sleep(poll_s)
    finally:
        bar.close()


class Lab:
    """One rheolab service.

    ``base_url`` is where it listens (``http://127.0.0.1:8080``; a path after the host, as
    behind a proxy, is kept); ``token`` the bearer token of a server started with
    ``--token`` (every POST then needs it; GETs never do); ``timeout_s`` how long one
    request may take (s). Use it as a context manager, or ``close()`` it.
    """

    def __init__(self, base_url: str, token: str | None = None, timeout_s: float = 60.0):
        headers = {"Authorization": f"Bearer {token}"} if token else {}
        #: The service's base URL, without a trailing slash (the dashboard's pages are under it).
        self.url = base_url.rstrip("/")
        self._http = httpx.Client(base_url=self.url, headers=headers, timeout=timeout_s)

    def __enter__(self) -> Lab:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        """Closes the connections."""
        self._http.close()

    def _request(
        self,
        method: str,
        path: str,
        *,
        params: Mapping[str, Any] | None = None,
        json: Any = None,
        **path_params: Any,
    ) -> httpx.Response:
        """Makes one operation of the contract: ``path`` is its path in the document, its
        ``{id}`` and ``{name}`` filled in from ``path_params``. A POST without a body sends
        ``{}``, since every write must be JSON. Raises RheolabError on an error answer."""
        url = path.format(**{k: quote(str(v), safe="") for k, v in path_params.items()})
        if method == "POST" and json is None:
            json = {}
        query = _query(params or {})
        try:
            response = self._http.request(method, url, params=query, json=json)
        except httpx.RemoteProtocolError:
            # The server may close a kept-alive connection just as it is reused (it does after
            # a 401, a write it refused before reading its body): a GET is safe to send again,
            # on a new connection.
            if method != "GET":
                raise
            response = self._http.request(method, url, params=query, json=json)
        if response.is_error:
            raise RheolabError(_problem(response))
        return response

    def _stream(self, method: str, path: str, **path_params: Any) -> Iterator[str]:
        """The lines of a streamed answer (server-sent events), the request made as
        `_request` makes it."""
        url = path.format(**{k: quote(str(v), safe="") for k, v in path_params.items()})
        with self._http.stream(method, url) as response:
            if response.is_error:
                response.read()
                raise RheolabError(_problem(response))
            yield from response.iter_lines()

    # The service.

    def health(self) -> dict[str, Any]:
        """The service's state (the `Health` schema): ``status`` (``ok``, ``degraded``), the
        database's state, ``queue_depth`` (runs), ``workers`` and ``workers_busy``. A
        degraded service answers 503, raised as RheolabError."""
        return self._request("GET", "/api/v1/health").json()

    def openapi(self) -> dict[str, Any]:
        """The service's OpenAPI 3.1 contract, as it serves it."""
        return self._request("GET", "/api/v1/openapi.json").json()

    def paper(self) -> dict[str, Any]:
        """The paper's catalogue (the `Catalogue` schema): its cases (full and reduced specs,
        their hashes) and the figure rows of ``docs/paper.md``."""
        return self._request("GET", "/api/v1/paper").json()

    # Runs.

    def check(self, spec: Spec) -> dict[str, Any]:
        """The pre-flight verdict of ``spec`` (the `Verdict` schema: ``dt`` (s), every
        time-step limit (s), ``mach`` (–), the cost, the predicted moduli); runs nothing."""
        return self._request("POST", "/api/v1/check", json=spec).json()

    def submit_experiment(self, spec: Spec, rerun: bool = False) -> Run:
        """Queues one ``spec``; a spec already completed at this code version is answered
        by that run (unless ``rerun``). ``Run.submitted`` holds the answer (`Submitted`:
        ``state``, ``spec_hash``, ``cached``, ``preflighted``)."""
        submitted = self._request("POST", "/api/v1/experiments", params={"rerun": rerun}, json=spec).json()
        return Run(self, submitted["id"], submitted)

    def run(self, run_id: int) -> Run:
        """A handle on run ``run_id`` (no request)."""
        return Run(self, run_id)

    def runs(
        self,
        sweep: int | None = None,
        scene: str | None = None,
        state: str | None = None,
        minimum: Mapping[str, float] | None = None,
        maximum: Mapping[str, float] | None = None,
        limit: int | None = None,
        offset: int | None = None,
    ) -> list[dict[str, Any]]:
        """Runs, newest first (each a `RunRow`), filtered by ``sweep`` id, ``scene``,
        ``state``, and ranges of spec paths or groups: ``minimum={"drive.strain_amplitude":
        0.1}`` keeps runs whose γ0 is at least 0.1, each bound in the unit of its path;
        ``limit`` (at most 500) rows from ``offset``."""
        ranges = {f"min.{p}": v for p, v in (minimum or {}).items()}
        ranges.update({f"max.{p}": v for p, v in (maximum or {}).items()})
        page = self._request(
            "GET",
            "/api/v1/runs",
            params={"sweep": sweep, "scene": scene, "state": state, "limit": limit, "offset": offset, **ranges},
        ).json()
        return page["runs"]

    # Sweeps.

    def submit_sweep(
        self,
        base_spec: Spec,
        axes: Mapping[str, Any],
        name: str | None = None,
        note: str | None = None,
        lve_tolerance: float | None = None,
        rerun: bool = False,
    ) -> Sweep:
        """Expands and queues a sweep of ``base_spec`` over ``axes``: each a dotted spec path
        and its values in that field's unit (a list, or ``{"log_from", "log_to", "points"}``),
        e.g. ``{"drive.strain_amplitude": [0.01, 0.1, 1]}`` (γ0, –). ``name`` (up to 200
        characters) and ``note`` are shown in the lists; ``lve_tolerance`` (–, a fraction,
        default 0.05) is how far G′ may leave its plateau in the linear region. Points whose
        spec already completed take that run's results (unless ``rerun``)."""
        created = self._request(
            "POST",
            "/api/v1/sweeps",
            params={"rerun": rerun},
            json={"base": base_spec, "axes": axes, "name": name, "note": note, "lve_tolerance": lve_tolerance},
        ).json()
        return Sweep(self, created["id"], created["runs"])

    def sweep(self, sweep_id: int) -> Sweep:
        """A handle on sweep ``sweep_id`` (no request)."""
        return Sweep(self, sweep_id)

    def sweeps(self, limit: int | None = None, offset: int | None = None) -> list[dict[str, Any]]:
        """The newest sweeps (each a `Summary`: ``state``, ``progress`` (0 to 1), ``counts``
        of runs by state), ``limit`` (at most 500) from ``offset``."""
        return self._request("GET", "/api/v1/sweeps", params={"limit": limit, "offset": offset}).json()["sweeps"]

    # Datasets.

    def upload_dataset(self, table: pd.DataFrame | str | os.PathLike[str], name: str | None = None) -> Dataset:
        """Imports a measured frequency or amplitude sweep: a DataFrame (written as CSV, its
        column names the header: rheolab's own ``omega (rad/s)``, ``G' (Pa)``, ``G'' (Pa)``
        … as ``Sweep.moduli()`` gives them), or the path of a CSV file (UTF-8; rheolab's
        table, or a TA TRIOS or Anton Paar RheoCompass export, whose units the server reads
        from its header). ``name`` (1 to 200 characters) defaults to the file's stem; a
        DataFrame needs one. A bad table is a 422 naming its row and column."""
        if isinstance(table, pd.DataFrame):
            if name is None:
                raise ValueError("a dataset from a DataFrame needs a name")
            csv = table.to_csv(index=False)
        else:
            path = Path(table)
            csv = path.read_text(encoding="utf-8")
            name = path.stem if name is None else name
        created = self._request("POST", "/api/v1/datasets", json={"name": name, "csv": csv}).json()
        return Dataset(self, created["id"])

    def dataset(self, dataset_id: int) -> Dataset:
        """A handle on dataset ``dataset_id`` (no request)."""
        return Dataset(self, dataset_id)

    def datasets(self, limit: int | None = None, offset: int | None = None) -> list[dict[str, Any]]:
        """The datasets, newest first (each a `DatasetSummary`: ``id``, ``name``,
        ``created_ms`` (ms since the Unix epoch), ``points``)."""
        return self._request("GET", "/api/v1/datasets", params={"limit": limit, "offset": offset}).json()["datasets"]

    # Calibrations.

    def submit_calibration(
        self,
        dataset: int,
        base_spec: Spec,
        budget: int | None = None,
        soft: bool = False,
        name: str | None = None,
    ) -> Calibration:
        """Starts a calibration of the `oscillatory_shear` ``base_spec`` against dataset
        ``dataset``: the modulus (Pa, or ε_CS in J) and the viscosity (Pa s) whose simulated
        G′, G″ match the dataset's, with ``soft`` also ε_Soft/ε_CS (–). ``budget`` is the
        most runs it may spend (evaluations × the dataset's points; default 60; two
        parameters need at least 5 evaluations). Each evaluation is a sweep named after
        ``name``. The same calibration still running is answered by that one."""
        created = self._request(
            "POST",
            "/api/v1/calibrations",
            json={"dataset": dataset, "base": base_spec, "budget": budget, "soft": soft, "name": name},
        ).json()
        return Calibration(self, created["id"])

    def calibration(self, calibration_id: int) -> Calibration:
        """A handle on calibration ``calibration_id`` (no request)."""
        return Calibration(self, calibration_id)

    def calibrations(self, limit: int | None = None, offset: int | None = None) -> list[dict[str, Any]]:
        """The calibrations, newest first (each a `CalibrationBody`)."""
        page = self._request("GET", "/api/v1/calibrations", params={"limit": limit, "offset": offset}).json()
        return page["calibrations"]


class Run:
    """A run of the lab: ``id``, and ``submitted`` (the `Submitted` answer) when this client
    submitted it."""

    def __init__(self, lab: Lab, run_id: int, submitted: dict[str, Any] | None = None):
        self._lab = lab
        self.id = run_id
        self.submitted = submitted

    def __repr__(self) -> str:
        return f"Run({self.id})"

    def show(self) -> dict[str, Any]:
        """The run (the `RunRow` schema): ``state``, ``progress`` (0 to 1), ``eta_s`` (s),
        ``wall_time_s`` (s), its normalised ``spec``, and its ``report`` once it ended (the
        scene's measurements in SI units, the stability verdict)."""
        return self._lab._request("GET", "/api/v1/runs/{id}", id=self.id).json()

    def report(self) -> dict[str, Any] | None:
        """The run's report (the `Report` schema), None until it ended with one: its
        ``status``, the scene's ``result`` (its measurements, SI units: stresses in Pa,
        moduli in Pa, times in s), the stability verdict, ``particles``, ``steps`` and
        ``wall_time_s`` (s)."""
        return self.show()["report"]

    def cancel(self) -> dict[str, Any]:
        """Cancels the run: at once if queued, within a second if running. An ended run is
        a 409, raised as RheolabError."""
        return self._lab._request("POST", "/api/v1/runs/{id}/cancel", id=self.id).json()

    def events(self) -> Iterator[dict[str, Any]]:
        """The run's server-sent events until it ends: each a dict of ``event``
        (``progress``, then one ``end``), ``state``, ``progress`` (0 to 1) and ``eta_s``
        (s, None until the server can tell)."""
        for event, data in _server_sent_events(self._lab._stream("GET", "/api/v1/runs/{id}/events", id=self.id)):
            yield {"event": event, **json.loads(data)}

    def wait(self, progress: bool = True) -> dict[str, Any]:
        """Follows the run's events until it ends, with a progress bar showing the server's
        ETA (s) unless ``progress`` is false; returns the ended run (see ``show``)."""
        bar = _Bar(f"run {self.id}", progress)
        try:
            for event in self.events():
                eta = event.get("eta_s")
                bar.update(event.get("progress"), event.get("state", "") + (f", ETA {eta:.0f} s" if eta else ""))
        finally:
            bar.close()
        return self.show()

    def moduli(self) -> pd.DataFrame:
        """The run's row of the rheometer table, columns as the server's CSV names them with
        their units (``gamma0 (-)``, ``omega (rad/s)``, ``G' (Pa)``, ``G'' (Pa)``, their
        standard errors (Pa), ``tan_delta (-)``, ``delta (deg)``, ``|G*| (Pa)``,
        ``|eta*| (Pa s)``, ``I3/I1 (-)``, ``clean``, ``corrected``, and for a bulk box
        ``N1 (Pa)`` and ``N1 2omega amplitude (Pa)``, NaN between plates); empty until an
        oscillatory run ends."""
        return _table(self._lab._request("GET", "/api/v1/runs/{id}/moduli", params={"format": "csv"}, id=self.id).text)

    def energy(self) -> pd.DataFrame:
        """A collapse run's energy series: ``t`` (s), ``kinetic``, ``gravitational``,
        ``internal``, ``elastic``, ``total`` (J, relative to the start where the scene says
        so); empty for other scenes."""
        rows = self._lab._request("GET", "/api/v1/runs/{id}/energy", id=self.id).json()["energy"]
        return pd.DataFrame(rows, columns=ROW_COLUMNS["EnergySample"])

    def summary(self) -> pd.DataFrame:
        """The run's summary as its scene reports it (the run page's table): one row a fact,
        ``name``, ``value`` and ``unit`` for a number (NaN where not finite), ``text`` for a
        word; empty until the run has a report."""
        facts = self._lab._request("GET", "/api/v1/runs/{id}/summary", id=self.id).json()["facts"]
        return pd.DataFrame(facts, columns=["name", "value", "unit", "text"])

    def profile(self) -> pd.DataFrame:
        """A pipe run's velocity profile: ``r`` (m), ``u`` and ``u_std`` (m/s), ``n``
        (particles a bin); empty for other scenes."""
        rows = self._lab._request("GET", "/api/v1/runs/{id}/profile", id=self.id).json()["profile"]
        return pd.DataFrame(rows, columns=ROW_COLUMNS["ProfileBin"])

    def figures(self) -> list[str]:
        """The names of the run's figures (none until it has a report)."""
        return self._lab._request("GET", "/api/v1/runs/{id}/plots", id=self.id).json()["plots"]

    def figure(self, name: str) -> str:
        """The run's figure ``name`` (one of ``figures()``) as SVG text."""
        return self._lab._request("GET", "/api/v1/runs/{id}/plots/{name}", id=self.id, name=name).text


@dataclass(frozen=True)
class FlowCurve:
    """A sweep's flow curve.

    ``points``: one row per steady-shear run, columns as the server's CSV names them with
    their units (``shear_rate (1/s)``, ``stress (Pa)``, ``viscosity (Pa s)``,
    ``normal_stress (Pa)``, ``steady``). ``fits``: the laws fitted to the steady points
    (each ``model``, ``fitted``, ``parameters`` with ``value`` and standard error ``se`` in
    their ``unit``, ``residual`` (–)); ``unfitted``: the laws that could not be, with why;
    ``same_material``: the lab's oscillatory runs of the material (|η*|(ω), Pa s against
    rad/s, for Cox–Merz) and its pipe runs' Bingham yield stress (Pa).
    """

    points: pd.DataFrame
    fits: list[dict[str, Any]]
    unfitted: list[dict[str, Any]]
    same_material: dict[str, Any]


class Sweep:
    """A sweep of the lab: ``id``, and ``runs`` (its run ids in the order of the expansion)
    when this client submitted it."""

    def __init__(self, lab: Lab, sweep_id: int, runs: Sequence[int] | None = None):
        self._lab = lab
        self.id = sweep_id
        self.runs = list(runs) if runs is not None else None

    def __repr__(self) -> str:
        return f"Sweep({self.id})"

    def show(self) -> dict[str, Any]:
        """The sweep (the `Sweep` schema): ``state`` (``queued``, ``running``, ``completed``
        once every run ended), ``progress`` (0 to 1), ``runs`` (how many), ``counts`` of runs
        by state, its normalised ``base`` and its ``axes``."""
        return self._lab._request("GET", "/api/v1/sweeps/{id}", id=self.id).json()

    def wait(self, progress: bool = True, poll_s: float = 0.5, timeout_s: float | None = None) -> dict[str, Any]:
        """Waits until every run has ended, polling every ``poll_s`` (s), with a progress bar
        of the server's progress, its counts by state and the server's ETA (s, at the
        sweep's pace so far), unless ``progress`` is false; TimeoutError after ``timeout_s`` (s). Returns the
        ended sweep (see ``show``): its ``counts`` tell how many runs completed."""

        def counts(sweep: dict[str, Any]) -> str:
            eta = sweep.get("eta_s")
            by_state = ", ".join(f"{state} {n}" for state, n in sweep["counts"].items())
            return by_state + (f", ETA {eta:.0f} s" if eta is not None else "")

        bar = _Bar(f"sweep {self.id}", progress)
        return _wait(self.show, lambda s: s["state"] == "completed", counts, bar, poll_s, timeout_s)

    def cancel(self) -> dict[str, Any]:
        """Cancels every queued or running run: ``{id, cancel_requested}`` (how many runs
        were asked); a 409 (RheolabError) if every run had ended."""
        return self._lab._request("POST", "/api/v1/sweeps/{id}/cancel", id=self.id).json()

    def moduli(self) -> pd.DataFrame:
        """The sweep's rheometer table, one row per ended oscillatory run, parsed from the
        server's CSV: columns as it names them with their units (``run_id``,
        ``gamma0 (-)``, ``omega (rad/s)``, ``G' (Pa)``, ``G'' (Pa)``, ``G' standard error
        (Pa)``, ``G'' standard error (Pa)``, ``tan_delta (-)``, ``delta (deg)``,
        ``|G*| (Pa)``, ``|eta*| (Pa s)``, ``I3/I1 (-)``, ``clean``, ``corrected``, and for a bulk box
        ``N1 (Pa)`` and ``N1 2omega amplitude (Pa)``, NaN between plates); a value
        the run has not (an unstable run's moduli) is NaN."""
        return _table(self._lab._request("GET", "/api/v1/sweeps/{id}/moduli", params={"format": "csv"}, id=self.id).text)

    def fit(self, model: str) -> dict[str, Any]:
        """A model (``maxwell``, ``maxwell:N`` up to 8 modes, ``kelvin_voigt``, ``zener``,
        ``burgers``, ``fractional_maxwell``) fitted to the clean rows, G′ and G″ together in
        log space (the `Fit` schema): each parameter's ``value`` and ``standard_error`` in
        its ``unit`` (Pa, s, Pa s, –), the RMS log residual (–), AIC and BIC (–)."""
        return self._lab._request("GET", "/api/v1/sweeps/{id}/fit", params={"model": model}, id=self.id).json()

    def flow_curve(self) -> FlowCurve:
        """The flow curve of a sweep over ``drive.shear_rate``: its points as a table and the
        laws fitted to them with their standard errors (see `FlowCurve`)."""
        csv = self._lab._request("GET", "/api/v1/sweeps/{id}/flow-curve", params={"format": "csv"}, id=self.id)
        curve = self._lab._request("GET", "/api/v1/sweeps/{id}/flow-curve", id=self.id).json()
        fits = curve["fits"]
        return FlowCurve(_table(csv.text), fits["fits"], fits["unfitted"], curve["same_material"])

    def phase_map(self, x: str, y: str, color: str | None = None) -> pd.DataFrame:
        """One row per run: ``run_id``, ``x`` and ``y`` (the values of the spec paths, groups
        or results named, in their units), ``color`` (default the run's status) and
        ``state``."""
        points = self._lab._request(
            "GET", "/api/v1/sweeps/{id}/phase-map", params={"x": x, "y": y, "color": color}, id=self.id
        ).json()["points"]
        return pd.DataFrame(points, columns=ROW_COLUMNS["MapPointBody"])

    def figure(
        self,
        name: str,
        against: str | None = None,
        x: str | None = None,
        y: str | None = None,
        color: str | None = None,
        fit: str | None = None,
        dataset: int | None = None,
    ) -> str:
        """The sweep's figure ``name`` as SVG text: ``moduli`` (``against`` ``gamma0`` or
        ``omega``; a model's ``fit`` over it, a measured ``dataset`` id drawn beside it),
        ``phase-map`` (``x``, ``y``, ``color``), ``convergence``, ``flow-curve``, ``laos``."""
        return self._lab._request(
            "GET",
            "/api/v1/sweeps/{id}/plots/{name}",
            params={"against": against, "x": x, "y": y, "color": color, "fit": fit, "dataset": dataset},
            id=self.id,
            name=name,
        ).text


class Dataset:
    """A measured dataset of the lab: ``id``."""

    def __init__(self, lab: Lab, dataset_id: int):
        self._lab = lab
        self.id = dataset_id

    def __repr__(self) -> str:
        return f"Dataset({self.id})"

    def show(self) -> dict[str, Any]:
        """The dataset (the `Dataset` schema): ``name``, ``created_ms`` (ms since the Unix
        epoch) and its ``points``."""
        return self._lab._request("GET", "/api/v1/datasets/{id}", id=self.id).json()

    def points(self) -> pd.DataFrame:
        """Its points in file order: ``omega`` (rad/s; NaN in a file without frequencies),
        ``gamma0`` (–, a fraction: 1 % is 0.01; NaN without strains), ``g_storage`` and
        ``g_loss`` (Pa)."""
        return pd.DataFrame(self.show()["points"], columns=ROW_COLUMNS["Measured"])


class Calibration:
    """A calibration of the lab: ``id``."""

    def __init__(self, lab: Lab, calibration_id: int):
        self._lab = lab
        self.id = calibration_id

    def __repr__(self) -> str:
        return f"Calibration({self.id})"

    def show(self) -> dict[str, Any]:
        """The calibration (the `CalibrationBody` schema): ``state`` (``running``,
        ``completed``, ``cancelled``, ``failed``), ``progress`` (runs asked for over the
        budget, 0 to 1), its evaluation ``sweeps``, ``figure`` (a path of the API) and
        ``result``: each parameter's ``value`` and ``standard_error`` in its ``unit``, the
        misfit (–), the measured points beside the simulated ones (Pa)."""
        return self._lab._request("GET", "/api/v1/calibrations/{id}", id=self.id).json()

    def wait(self, progress: bool = True, poll_s: float = 0.5, timeout_s: float | None = None) -> dict[str, Any]:
        """Waits until the calibration ends, polling every ``poll_s`` (s), with a progress
        bar of its budget spent unless ``progress`` is false; TimeoutError after
        ``timeout_s`` (s). Returns the ended calibration (see ``show``)."""
        bar = _Bar(f"calibration {self.id}", progress)
        return _wait(self.show, lambda c: c["state"] != "running", lambda c: c["state"], bar, poll_s, timeout_s)

    def cancel(self) -> dict[str, Any]:
        """Asks the calibration to stop: ``{id, state}``, ``running`` until its driver sees it
        (within 0.2 s), then ``cancelled``, keeping its result so far; a 409 (RheolabError)
        if it had ended."""
        return self._lab._request("POST", "/api/v1/calibrations/{id}/cancel", id=self.id).json()
