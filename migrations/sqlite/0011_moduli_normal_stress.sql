-- The normal stress difference N1 = σ_xx − σ_yy (Pa) of a bulk (Lees–Edwards) oscillation
-- beside its moduli: its mean and its 2ω amplitude; null between plates.
ALTER TABLE moduli ADD COLUMN n1 DOUBLE PRECISION;
ALTER TABLE moduli ADD COLUMN n1_second_harmonic DOUBLE PRECISION;
