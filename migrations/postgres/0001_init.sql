-- The store of the service: sweeps, runs (also the job queue) and the typed result tables.
-- PostgreSQL DDL of the same schema as migrations/sqlite/0001_init.sql: times are BIGINT
-- milliseconds since the Unix epoch, JSON is TEXT.

CREATE TABLE sweeps (
    id BIGSERIAL PRIMARY KEY,
    base TEXT NOT NULL,
    axes TEXT NOT NULL,
    created_ms BIGINT NOT NULL
);

CREATE TABLE runs (
    id BIGSERIAL PRIMARY KEY,
    sweep_id BIGINT REFERENCES sweeps (id),
    spec TEXT NOT NULL,
    spec_hash TEXT NOT NULL,
    scene TEXT NOT NULL,
    state TEXT NOT NULL,
    progress DOUBLE PRECISION NOT NULL DEFAULT 0,
    eta_s DOUBLE PRECISION,
    created_ms BIGINT NOT NULL,
    started_ms BIGINT,
    finished_ms BIGINT,
    wall_time_s DOUBLE PRECISION,
    report TEXT,
    verdict TEXT,
    version TEXT NOT NULL,
    error TEXT,
    cancel_requested BOOLEAN NOT NULL DEFAULT FALSE,
    attempts BIGINT NOT NULL DEFAULT 0
);
CREATE INDEX runs_state ON runs (state, id);
CREATE INDEX runs_sweep ON runs (sweep_id);
CREATE INDEX runs_hash ON runs (spec_hash, version);

CREATE TABLE moduli (
    run_id BIGINT NOT NULL REFERENCES runs (id),
    gamma0 DOUBLE PRECISION NOT NULL,
    omega DOUBLE PRECISION NOT NULL,
    g_storage DOUBLE PRECISION,
    g_loss DOUBLE PRECISION,
    tan_delta DOUBLE PRECISION,
    phase_angle_deg DOUBLE PRECISION,
    g_complex_abs DOUBLE PRECISION,
    eta_complex_abs DOUBLE PRECISION,
    i3_i1 DOUBLE PRECISION,
    clean BOOLEAN NOT NULL,
    corrected BOOLEAN NOT NULL
);
CREATE INDEX moduli_run ON moduli (run_id);

CREATE TABLE profile (
    run_id BIGINT NOT NULL REFERENCES runs (id),
    r DOUBLE PRECISION NOT NULL,
    u DOUBLE PRECISION,
    u_std DOUBLE PRECISION,
    n BIGINT NOT NULL
);
CREATE INDEX profile_run ON profile (run_id);

CREATE TABLE energy (
    run_id BIGINT NOT NULL REFERENCES runs (id),
    t DOUBLE PRECISION NOT NULL,
    kinetic DOUBLE PRECISION,
    gravitational DOUBLE PRECISION,
    internal DOUBLE PRECISION,
    elastic DOUBLE PRECISION,
    total DOUBLE PRECISION
);
CREATE INDEX energy_run ON energy (run_id);
