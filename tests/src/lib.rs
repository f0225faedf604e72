//! Helpers for the end-to-end tests in `tests/`: the real `demcal` binary, run as a user runs it.

pub mod service;
pub mod signal;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;

/// Path of a file in the shared test data folder (`tests/data/`).
pub fn data(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("data").join(name)
}

/// The `demcal` binary of this workspace's target directory.
///
/// Cargo builds a test package's own binaries only, and `demcal` lives in `demcal-cli`. Under
/// cargo-nextest, which releases the build lock before running tests, the binary is (re)built here
/// so it is never stale; under plain `cargo test`, which holds the lock, it must have been built
/// first (`scripts/test.sh` does), and a missing binary fails with that instruction.
pub fn demcal_bin() -> &'static Path {
    static BIN: OnceLock<PathBuf> = OnceLock::new();
    BIN.get_or_init(|| {
        let exe = std::env::current_exe().expect("test executable path");
        // target/<profile>/deps/<test> → target/<profile>/demcal
        let profile_dir = exe.parent().and_then(Path::parent).expect("target profile dir").to_path_buf();
        let bin = profile_dir.join(format!("demcal{}", std::env::consts::EXE_SUFFIX));
        if std::env::var_os("NEXTEST").is_some() {
            let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
            let mut cmd = Command::new(cargo);
            cmd.args(["build", "--quiet", "-p", "demcal-cli", "--bin", "demcal"]);
            if profile_dir.file_name().is_some_and(|n| n == "release") {
                cmd.arg("--release");
            }
            let status = cmd.current_dir(env!("CARGO_MANIFEST_DIR")).status().expect("run cargo build");
            assert!(status.success(), "cargo build -p demcal-cli failed");
        }
        assert!(bin.exists(), "{} is missing: run `cargo build -p demcal-cli` first", bin.display());
        bin
    })
}

/// Runs `demcal` with arguments and returns its output.
pub fn demcal(args: &[&str]) -> Output {
    Command::new(demcal_bin()).args(args).output().expect("run demcal")
}

/// Stdout as text.
pub fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// Stderr as text.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A fresh folder under the system's temporary folder, removed with everything in it when the
/// value is dropped, unless the test is failing: then it stays, for a look at what the test left
/// (its path is in the folder's name and in most failure messages).
#[derive(Debug)]
pub struct Scratch {
    /// The folder to remove.
    root: PathBuf,
    /// What the value stands for: the folder, or a file in it.
    path: PathBuf,
}

impl Scratch {
    /// The path `name` inside the folder (not created), for a command that makes it itself; the
    /// folder is still removed when the value is dropped.
    pub fn within(mut self, name: &str) -> Scratch {
        self.path = self.root.join(name);
        self
    }
}

impl std::ops::Deref for Scratch {
    type Target = Path;
    fn deref(&self) -> &Path {
        &self.path
    }
}

impl AsRef<Path> for Scratch {
    fn as_ref(&self) -> &Path {
        &self.path
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        if !std::thread::panicking() {
            let _ = std::fs::remove_dir_all(&self.root);
        }
    }
}

/// Writes `contents` to a fresh temporary file named `name`; the value stands for its path.
pub fn temp_file(name: &str, contents: &str) -> Scratch {
    let dir = std::env::temp_dir().join(format!("demcal-test-{}-{}", std::process::id(), unique()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let path = dir.join(name);
    std::fs::write(&path, contents).expect("write temp file");
    Scratch { root: dir, path }
}

/// A fresh temporary folder.
pub fn temp_dir(name: &str) -> Scratch {
    let dir = std::env::temp_dir().join(format!("demcal-test-{}-{}-{name}", std::process::id(), unique()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp dir");
    Scratch { root: dir.clone(), path: dir }
}

fn unique() -> u64 {
    use std::sync::atomic::{AtomicU64, Ordering};
    static N: AtomicU64 = AtomicU64::new(0);
    N.fetch_add(1, Ordering::Relaxed)
}
