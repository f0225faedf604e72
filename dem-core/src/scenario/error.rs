//! Why a scenario could not be read or built.

/// Why a scenario could not be read or built. Every message names the place: the file and line
/// for parse errors, the field path (`walls[0].shape.radius`) for values.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ScenarioError {
    /// The file could not be read.
    #[error("cannot read {path}: {reason}")]
    Io {
        /// The file.
        path: String,
        /// The operating system's reason.
        reason: String,
    },
    /// The text is not TOML (or JSON), or does not fit the format: an unknown or missing field,
    /// a wrong type. The message is the parser's, with the line and column.
    #[error("{source_name}: {message}")]
    Parse {
        /// The file name, or `<string>`.
        source_name: String,
        /// 1-based line of the error, when the parser gives one.
        line: Option<usize>,
        /// 1-based column.
        column: Option<usize>,
        /// The parser's message.
        message: String,
    },
    /// A value is out of range, or names something that does not exist.
    #[error("{field}: {reason}")]
    Invalid {
        /// Path of the field, `pairs[1].materials`.
        field: String,
        /// What is wrong.
        reason: String,
    },
}

impl ScenarioError {
    /// An invalid value at `field`.
    pub fn invalid(field: impl Into<String>, reason: impl Into<String>) -> Self {
        ScenarioError::Invalid { field: field.into(), reason: reason.into() }
    }

    /// The field path of an [`ScenarioError::Invalid`].
    pub fn field(&self) -> Option<&str> {
        match self {
            ScenarioError::Invalid { field, .. } => Some(field),
            _ => None,
        }
    }

    /// A TOML error, with its line and column worked out from the byte span.
    pub(crate) fn from_toml(source_name: &str, text: &str, e: toml::de::Error) -> Self {
        let (line, column) = match e.span() {
            Some(span) => {
                let before = &text[..span.start.min(text.len())];
                let line = before.matches('\n').count() + 1;
                let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
                (Some(line), Some(column))
            }
            None => (None, None),
        };
        // toml's Display already reads "TOML parse error at line L, column C" with the line shown.
        ScenarioError::Parse { source_name: source_name.to_owned(), line, column, message: e.to_string() }
    }

    /// A JSON error; serde_json's message ends "at line L column C".
    pub(crate) fn from_json(source_name: &str, e: serde_json::Error) -> Self {
        let (line, column) = if e.line() > 0 { (Some(e.line()), Some(e.column())) } else { (None, None) };
        ScenarioError::Parse { source_name: source_name.to_owned(), line, column, message: e.to_string() }
    }
}
