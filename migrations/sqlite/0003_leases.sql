-- Leases: the worker holding a running run (`host:pid:worker:nonce`) and when its hold lapses
-- (ms since the Unix epoch). Heartbeats push the expiry forward; a run whose lease lapsed is
-- taken by another worker (attempts + 1), and only the holder may end a run.
ALTER TABLE runs ADD COLUMN lease_owner TEXT;
ALTER TABLE runs ADD COLUMN lease_expires_ms BIGINT;
