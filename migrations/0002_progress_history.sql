-- The time series of each run's current attempt (kinetic energy and angle estimate against
-- simulated time), from the progress reports the worker sends with its heartbeats, for the
-- dashboard's charts. Bounded per run: past a limit the store thins it to every other point, so a
-- long run keeps its whole history at a coarser step. A new attempt starts a new series.

CREATE TABLE progress_samples (
    id               INTEGER PRIMARY KEY AUTOINCREMENT,
    run_id           TEXT NOT NULL REFERENCES runs (id) ON DELETE CASCADE,
    attempt          INTEGER NOT NULL,
    fraction         REAL NOT NULL,
    sim_time_s       REAL NOT NULL,
    kinetic_energy_j REAL NOT NULL,
    angle_deg        REAL,
    elapsed_s        REAL NOT NULL
);
CREATE INDEX progress_samples_by_run ON progress_samples (run_id, id);
