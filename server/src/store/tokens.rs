//! Bearer tokens: random, shown once, stored as SHA-256 hashes.

use super::{Result, Store, now};
use sha2::{Digest, Sha256};
use uuid::Uuid;
use wire::Role;

/// Prefix of every token, so a leaked one is recognisable in logs and secret scanners.
pub const TOKEN_PREFIX: &str = "dmc_";

fn hash(token: &str) -> String {
    Sha256::digest(token.as_bytes()).iter().map(|b| format!("{b:02x}")).collect()
}

impl Store {
    /// Creates a token of `role`; returns its id and the token itself (the only time it is seen).
    pub async fn create_token(&self, role: Role, label: Option<&str>) -> Result<(Uuid, String)> {
        let mut bytes = [0u8; 32];
        getrandom::fill(&mut bytes).map_err(|e| super::StoreError::State(format!("no randomness: {e}")))?;
        let token: String = TOKEN_PREFIX
            .chars()
            .chain(bytes.iter().flat_map(|b| format!("{b:02x}").chars().collect::<Vec<_>>()))
            .collect();
        let id = Uuid::now_v7();
        sqlx::query("INSERT INTO tokens (id, hash, role, label, created_at) VALUES (?, ?, ?, ?, ?)")
            .bind(id.to_string())
            .bind(hash(&token))
            .bind(role.as_str())
            .bind(label)
            .bind(now())
            .execute(&self.pool)
            .await?;
        Ok((id, token))
    }

    /// The role of a token, if it is one of ours.
    pub async fn token_role(&self, token: &str) -> Result<Option<Role>> {
        let role: Option<String> = sqlx::query_scalar("SELECT role FROM tokens WHERE hash = ?")
            .bind(hash(token))
            .fetch_optional(&self.pool)
            .await?;
        Ok(role.and_then(|r| Role::parse(&r)))
    }
}
