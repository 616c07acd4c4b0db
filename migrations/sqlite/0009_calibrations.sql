-- Inverse calibrations (and, below, the LVE tolerance of a sweep): a dataset matched by the material parameters of a base spec. The
-- search's state is its result (JSON TEXT, rewritten after every evaluation); the sweeps of
-- its evaluations, in order, are a JSON array of sweep ids. Times are ms since the Unix epoch.
CREATE TABLE calibrations (
    id INTEGER PRIMARY KEY,
    name TEXT,
    dataset_id BIGINT NOT NULL REFERENCES datasets (id),
    base TEXT NOT NULL,
    budget BIGINT NOT NULL,
    soft BOOLEAN NOT NULL,
    state TEXT NOT NULL,
    result TEXT,
    sweeps TEXT NOT NULL,
    error TEXT,
    created_ms BIGINT NOT NULL,
    finished_ms BIGINT
);

-- The LVE tolerance of a sweep's amplitude-sweep analysis (a fraction); null: the default 0.05.
ALTER TABLE sweeps ADD COLUMN lve_tolerance DOUBLE PRECISION;
