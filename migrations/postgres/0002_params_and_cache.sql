-- Numeric spec parameters of a run, flattened to dotted paths (`fluid.viscosity.mu`) and the
-- dimensionless groups (`pi1`, `pi2`, `ga`), so `GET /runs` can filter on parameter ranges.
CREATE TABLE run_params (
    run_id BIGINT NOT NULL REFERENCES runs (id),
    path TEXT NOT NULL,
    value DOUBLE PRECISION NOT NULL
);
CREATE INDEX run_params_path ON run_params (path, value);
CREATE INDEX run_params_run ON run_params (run_id);

-- A sweep point answered from the store: the run whose report and results were copied.
ALTER TABLE runs ADD COLUMN cached_from BIGINT REFERENCES runs (id);
