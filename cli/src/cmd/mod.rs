//! One module per subcommand.

pub mod bench;
pub mod calibrate;
pub mod campaign;
pub mod design;
pub mod fit;
pub mod optimize;
pub mod run;
pub mod server;
pub mod token;
pub mod trial;
pub mod worker;

/// Logs to stderr with `tracing`, `RUST_LOG` choosing what (default: info).
pub fn logging() {
    let filter = tracing_subscriber::EnvFilter::try_from_default_env()
        .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("info"));
    let _ = tracing_subscriber::fmt().with_env_filter(filter).with_writer(std::io::stderr).try_init();
}

/// Logs warnings and errors only (the command prints its own progress), `RUST_LOG` overriding.
pub fn logging_quiet() {
    let filter = tracing_subscriber::EnvFilter::try_from_default_env()
        .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("warn"));
    let _ = tracing_subscriber::fmt().with_env_filter(filter).with_writer(std::io::stderr).try_init();
}
