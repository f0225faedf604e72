//! `demcal token create`: a bearer token, written straight into the server's database (run it
//! on the server's machine; the first admin token can only be made this way).

use anyhow::{Context, Result};
use clap::{Args, Subcommand};
use std::path::PathBuf;
use wire::Role;

/// Arguments of `demcal token`.
#[derive(Debug, Args)]
pub struct TokenArgs {
    #[command(subcommand)]
    pub action: TokenAction,
}

/// What to do with tokens.
#[derive(Debug, Subcommand)]
pub enum TokenAction {
    /// Create a token and print it (it is stored hashed and never shown again).
    Create {
        /// `admin`, `submit`, `worker` or `read`.
        #[arg(long)]
        role: String,
        /// A note for people ("node 7").
        #[arg(long)]
        label: Option<String>,
        /// The server's SQLite database file.
        #[arg(long, default_value = super::server::DEFAULT_DB)]
        db: PathBuf,
    },
}

/// Runs `demcal token`.
pub fn run(args: TokenArgs) -> Result<()> {
    match args.action {
        TokenAction::Create { role, label, db } => {
            let role = Role::parse(&role)
                .with_context(|| format!("--role: unknown role {role:?} (known: admin, submit, worker, read)"))?;
            let rt = tokio::runtime::Runtime::new()?;
            let token = rt.block_on(async {
                let store = server::Store::open(&db).await.with_context(|| format!("open {}", db.display()))?;
                let (_, token) = store.create_token(role, label.as_deref()).await?;
                store.pool().close().await;
                Ok::<_, anyhow::Error>(token)
            })?;
            println!("{token}");
            Ok(())
        }
    }
}
