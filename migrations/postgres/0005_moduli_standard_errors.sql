-- Standard errors of the rheometer table's G′ and G″ (Pa), beside the moduli.
ALTER TABLE moduli ADD COLUMN g_storage_se DOUBLE PRECISION;
ALTER TABLE moduli ADD COLUMN g_loss_se DOUBLE PRECISION;
