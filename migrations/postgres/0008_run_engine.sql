-- The engine a run's spec asks for (`run.engine`: 'rheolab' or 'lammps'), so that a claim can
-- route it: a worker on rheolab's engine never claims a run that asks for LAMMPS.
ALTER TABLE runs ADD COLUMN engine TEXT NOT NULL DEFAULT 'rheolab';
UPDATE runs SET engine = 'lammps' WHERE (spec::jsonb #>> '{run,engine}') = 'lammps';
