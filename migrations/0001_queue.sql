-- Campaigns, their run points (each a job of the queue), workers, tokens, events and files.
-- Times are Unix seconds (REAL); ids are UUID v7 text; JSON columns hold the wire types.

CREATE TABLE campaigns (
    id          TEXT PRIMARY KEY NOT NULL,
    name        TEXT NOT NULL,
    trial       TEXT NOT NULL,
    preset      TEXT NOT NULL,
    spec        TEXT NOT NULL,
    state       TEXT NOT NULL CHECK (state IN ('running', 'done', 'failed', 'cancelled')),
    stage_of    TEXT REFERENCES campaigns (id) ON DELETE SET NULL,
    verifies    TEXT REFERENCES campaigns (id) ON DELETE SET NULL,
    verify_rank INTEGER,
    created_at  REAL NOT NULL,
    finished_at REAL,
    analysis    TEXT,
    optimum     TEXT,
    chosen_rank INTEGER
);

CREATE TABLE runs (
    id            TEXT PRIMARY KEY NOT NULL,
    campaign_id   TEXT NOT NULL REFERENCES campaigns (id) ON DELETE CASCADE,
    run_order     INTEGER NOT NULL,
    std_order     INTEGER NOT NULL,
    point_type    TEXT NOT NULL,
    factors       TEXT NOT NULL,
    parameters    TEXT NOT NULL,
    seed          INTEGER NOT NULL,
    state         TEXT NOT NULL CHECK (state IN ('queued', 'running', 'done', 'failed', 'cancelled')),
    attempt       INTEGER NOT NULL DEFAULT 0,
    failures      INTEGER NOT NULL DEFAULT 0,
    not_before    REAL NOT NULL DEFAULT 0,
    lease_expires REAL,
    worker_id     TEXT,
    worker_name   TEXT,
    started_at    REAL,
    finished_at   REAL,
    progress      TEXT,
    response      REAL,
    error         TEXT,
    report        TEXT,
    wall_time_s   REAL,
    UNIQUE (campaign_id, run_order)
);

-- The queue: oldest campaign first (ids are time-ordered), then run order.
CREATE INDEX runs_by_queue ON runs (state, campaign_id, run_order);
CREATE INDEX runs_by_lease ON runs (state, lease_expires);

CREATE TABLE files (
    run_id  TEXT NOT NULL REFERENCES runs (id) ON DELETE CASCADE,
    name    TEXT NOT NULL,
    attempt INTEGER NOT NULL,
    content BLOB NOT NULL,
    PRIMARY KEY (run_id, name)
);

CREATE TABLE workers (
    id          TEXT PRIMARY KEY NOT NULL,
    name        TEXT NOT NULL,
    first_seen  REAL NOT NULL,
    last_seen   REAL NOT NULL,
    current_run TEXT,
    runs_done   INTEGER NOT NULL DEFAULT 0,
    run_seconds REAL NOT NULL DEFAULT 0
);

-- Bearer tokens, stored as SHA-256 hashes: the database never holds a usable token.
CREATE TABLE tokens (
    id         TEXT PRIMARY KEY NOT NULL,
    hash       TEXT NOT NULL UNIQUE,
    role       TEXT NOT NULL CHECK (role IN ('admin', 'submit', 'worker', 'read')),
    label      TEXT,
    created_at REAL NOT NULL
);

CREATE TABLE events (
    id          INTEGER PRIMARY KEY AUTOINCREMENT,
    at          REAL NOT NULL,
    kind        TEXT NOT NULL,
    campaign_id TEXT NOT NULL,
    run_id      TEXT,
    data        TEXT NOT NULL
);
CREATE INDEX events_by_campaign ON events (campaign_id, id);
