-- At most one live (queued or running) run of a spec outside sweeps, so that concurrent
-- submissions of one spec make one run: the insert of a second one meets this index and
-- returns the first. Live duplicates made before it are cancelled, the oldest kept.
UPDATE runs SET state = 'cancelled', cancel_requested = TRUE, finished_ms = created_ms,
    error = 'a duplicate of an earlier live run of the same spec (cancelled by migration 0004)'
WHERE sweep_id IS NULL AND state IN ('queued', 'running') AND EXISTS (
    SELECT 1 FROM runs AS earlier
    WHERE earlier.sweep_id IS NULL AND earlier.state IN ('queued', 'running')
        AND earlier.spec_hash = runs.spec_hash AND earlier.version = runs.version AND earlier.id < runs.id
);
CREATE UNIQUE INDEX runs_live_spec ON runs (spec_hash, version) WHERE sweep_id IS NULL AND state IN ('queued', 'running');
