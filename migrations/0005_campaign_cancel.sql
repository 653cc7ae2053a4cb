-- When a campaign was cancelled (its queued and leased cases failed, its solve
-- stopped); NULL while it runs. A cancelled campaign never starts its
-- train_when_complete run.
ALTER TABLE campaigns ADD COLUMN cancelled_ms INTEGER;
