-- What a training run is doing now ("training", "cross-validation fold 2/5", ...), for
-- progress displays; cross-validation results go into metrics_json.
ALTER TABLE training_runs ADD COLUMN phase TEXT NOT NULL DEFAULT '';
