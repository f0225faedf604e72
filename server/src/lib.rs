//! The demcal server.
//!
//! An axum HTTP API over an SQLite job queue (sqlx, migrations in the top-level `migrations/`):
//! campaigns of design points, leases for workers, streamed progress, and the response-surface
//! analysis of finished campaigns through the `rsm` crate. It is built under its own issue; the
//! workspace reserves its place now.
