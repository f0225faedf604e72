//! The demcal worker.
//!
//! Claims runs from the server over HTTP, runs the trial with `dem-core` on its own rayon pool,
//! heartbeats with progress and uploads results. It never touches the database. It is built under
//! its own issue; the workspace reserves its place now.
