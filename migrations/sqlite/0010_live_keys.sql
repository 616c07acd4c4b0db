-- A live sweep or calibration's identity, so that concurrent submissions of the same work make
-- one (issue 41): the key (a hash of what it computes and the code version) is set while it
-- may still run and cleared when it is found ended, and the unique index makes a second insert
-- of a live key a no-op that meets the first. NULLs are distinct: ended ones never collide.
ALTER TABLE sweeps ADD COLUMN live_key TEXT;
CREATE UNIQUE INDEX sweeps_live_key ON sweeps (live_key);
ALTER TABLE calibrations ADD COLUMN live_key TEXT;
CREATE UNIQUE INDEX calibrations_live_key ON calibrations (live_key);
-- A calibration's cancellation, asked by POST /calibrations/{id}/cancel and read by its driver.
ALTER TABLE calibrations ADD COLUMN cancel_requested BOOLEAN NOT NULL DEFAULT FALSE;
