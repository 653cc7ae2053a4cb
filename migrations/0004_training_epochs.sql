-- A training run's history, one row per epoch, appended as the run goes: rewriting a
-- JSON array of every epoch after each one made an epoch's cost grow with the epochs
-- before it. The arrays already stored move here; history_json stays, empty.
CREATE TABLE training_epochs (
    run_id          INTEGER NOT NULL REFERENCES training_runs(id),
    epoch           INTEGER NOT NULL,   -- 1-based
    train_loss      REAL,               -- MSE [%²]; NULL for a NaN
    validation_loss REAL,               -- MSE [%²]; NULL for a NaN
    seconds         REAL    NOT NULL,   -- wall time of the epoch [s]
    learning_rate   REAL    NOT NULL,
    PRIMARY KEY (run_id, epoch)
) WITHOUT ROWID;
INSERT OR REPLACE INTO training_epochs (run_id, epoch, train_loss, validation_loss, seconds, learning_rate)
SELECT r.id,
       json_extract(e.value, '$.epoch'),
       json_extract(e.value, '$.train_loss'),
       json_extract(e.value, '$.validation_loss'),
       COALESCE(json_extract(e.value, '$.seconds'), 0),
       COALESCE(json_extract(e.value, '$.learning_rate'), 0)
FROM training_runs AS r, json_each(r.history_json) AS e;
UPDATE training_runs SET history_json = '[]';
