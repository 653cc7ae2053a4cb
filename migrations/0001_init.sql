-- moorfarm coordinator schema. Times are Unix milliseconds.

-- Key/value settings of this database (hashed bearer tokens, schema facts).
CREATE TABLE settings (
    key   TEXT PRIMARY KEY,
    value TEXT NOT NULL
);

CREATE TABLE campaigns (
    id            INTEGER PRIMARY KEY,
    name          TEXT    NOT NULL,
    spec_json     TEXT    NOT NULL,          -- proto::api::CampaignSpec, model filled in
    created_ms    INTEGER NOT NULL,
    hydro_status  TEXT    NOT NULL DEFAULT 'pending'
                  CHECK (hydro_status IN ('pending', 'ready', 'failed')),
    hydro_hash    TEXT,                      -- key into hydro
    hydro_error   TEXT
);

-- Hydrodynamic databases, solved once per model and shared by campaigns.
CREATE TABLE hydro (
    hash          TEXT PRIMARY KEY,
    payload_json  TEXT    NOT NULL,          -- proto::api::HydroPayload
    created_ms    INTEGER NOT NULL
);

CREATE TABLE workers (
    id             TEXT PRIMARY KEY,
    name           TEXT    NOT NULL,
    jobs           INTEGER NOT NULL,
    registered_ms  INTEGER NOT NULL,
    last_seen_ms   INTEGER NOT NULL
);

CREATE TABLE cases (
    id                INTEGER PRIMARY KEY,
    campaign_id       INTEGER NOT NULL REFERENCES campaigns(id),
    kind              TEXT    NOT NULL CHECK (kind IN ('grid', 'lhs')),
    idx               INTEGER NOT NULL,
    r1                REAL    NOT NULL,
    r2                REAL    NOT NULL,
    r3                REAL    NOT NULL,
    status            TEXT    NOT NULL DEFAULT 'queued'
                      CHECK (status IN ('queued', 'leased', 'done', 'failed')),
    attempts          INTEGER NOT NULL DEFAULT 0,
    lease_token       TEXT,                  -- current lease, or the one whose trace was accepted
    lease_expires_ms  INTEGER,
    worker_id         TEXT,
    leased_ms         INTEGER,
    finished_ms       INTEGER,
    sim_wall_s        REAL,
    UNIQUE (campaign_id, kind, idx)
);
CREATE INDEX cases_queue ON cases (status, id);
CREATE INDEX cases_campaign ON cases (campaign_id, status);
CREATE INDEX cases_lease ON cases (lease_token);

-- Every failed attempt with its reason (expired lease, reported failure).
CREATE TABLE case_failures (
    id        INTEGER PRIMARY KEY,
    case_id   INTEGER NOT NULL REFERENCES cases(id),
    attempt   INTEGER NOT NULL,
    worker_id TEXT,
    reason    TEXT    NOT NULL,
    at_ms     INTEGER NOT NULL
);
CREATE INDEX case_failures_case ON case_failures (case_id);

-- Accepted traces: shape and checksum here, the bytes in a file under the data dir.
CREATE TABLE traces (
    case_id      INTEGER PRIMARY KEY REFERENCES cases(id),
    channels     INTEGER NOT NULL,
    samples      INTEGER NOT NULL,
    dt_s         REAL    NOT NULL,
    crc32        INTEGER NOT NULL,
    bytes        INTEGER NOT NULL,
    path         TEXT    NOT NULL,           -- relative to the data dir
    uploaded_ms  INTEGER NOT NULL
);
