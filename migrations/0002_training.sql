-- Training runs of the CNN on a campaign's dataset.
CREATE TABLE training_runs (
    id            INTEGER PRIMARY KEY,
    campaign_id   INTEGER NOT NULL REFERENCES campaigns(id),
    status        TEXT    NOT NULL DEFAULT 'queued'
                  CHECK (status IN ('queued', 'running', 'done', 'failed', 'cancelled')),
    request_json  TEXT    NOT NULL,        -- the start request (config, validation size)
    epoch         INTEGER NOT NULL DEFAULT 0,
    history_json  TEXT    NOT NULL DEFAULT '[]',
    metrics_json  TEXT,
    error         TEXT,
    restarts      INTEGER NOT NULL DEFAULT 0,
    dir           TEXT    NOT NULL,        -- run folder, relative to the data dir
    created_ms    INTEGER NOT NULL,
    started_ms    INTEGER,
    finished_ms   INTEGER
);
CREATE INDEX training_runs_campaign ON training_runs (campaign_id, status);
