//! Token roles.

use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

/// What a bearer token may do: `admin` everything; `submit` and `worker` each their own writes
/// and reading; `read` only reading.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum Role {
    /// Everything, and creating tokens.
    Admin,
    /// Submit, cancel, delete and retry campaigns and runs.
    Submit,
    /// Claim and run jobs.
    Worker,
    /// Look.
    Read,
}

impl Role {
    /// The name used on the command line and in the database.
    pub fn as_str(self) -> &'static str {
        match self {
            Role::Admin => "admin",
            Role::Submit => "submit",
            Role::Worker => "worker",
            Role::Read => "read",
        }
    }

    /// Parses a role name.
    pub fn parse(s: &str) -> Option<Role> {
        [Role::Admin, Role::Submit, Role::Worker, Role::Read].into_iter().find(|r| r.as_str() == s)
    }

    /// Whether a token of this role may do what `needed` allows.
    pub fn allows(self, needed: Role) -> bool {
        matches!(
            (self, needed),
            (Role::Admin, _) | (_, Role::Read) | (Role::Submit, Role::Submit) | (Role::Worker, Role::Worker)
        )
    }
}

/// `GET /api/v1/whoami`: what the caller's token may do, so a page shows only the actions it
/// may take.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, ToSchema)]
pub struct Whoami {
    /// The token's role; `None` for a reader without a token on an open-read server.
    pub role: Option<Role>,
    /// Whether the server lets anyone read without a token (`--open-read`).
    pub open_read: bool,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn roles_allow_what_they_name_and_reading() {
        assert!(Role::Admin.allows(Role::Worker) && Role::Admin.allows(Role::Submit));
        assert!(Role::Submit.allows(Role::Read) && !Role::Submit.allows(Role::Worker));
        assert!(Role::Worker.allows(Role::Read) && !Role::Worker.allows(Role::Submit));
        assert!(!Role::Read.allows(Role::Submit) && !Role::Read.allows(Role::Admin));
        assert_eq!(Role::parse("submit"), Some(Role::Submit));
        assert_eq!(Role::parse("root"), None);
    }
}
