#!/usr/bin/env bash
# The test command of the README: installs what the tests need when it is missing, then runs the
# whole suite. Safe to run on a fresh Debian machine with a Rust toolchain, and again and again.
set -euo pipefail
cd "$(dirname "$0")/.."

need_apt=()
command -v cc >/dev/null 2>&1 || need_apt+=(gcc)
# The dashboard's browser test (tests/tests/dashboard.rs) drives Debian's chromium headless.
[ -x /usr/bin/chromium ] || need_apt+=(chromium)
[ -x /usr/bin/chromedriver ] || need_apt+=(chromium-driver)
if [ ${#need_apt[@]} -gt 0 ]; then
  echo "installing Debian packages: ${need_apt[*]}"
  if [ "$(id -u)" -eq 0 ]; then sudo=""; else sudo="sudo"; fi
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq "${need_apt[@]}"
fi
if ! command -v cargo >/dev/null 2>&1; then
  echo "error: cargo is not installed; install a Rust toolchain (rustup) first" >&2
  exit 1
fi

cargo fmt --all -- --check || { echo "error: code is not formatted; run cargo fmt --all" >&2; exit 1; }

# The end-to-end tests run the real binary; build it first so plain `cargo test` finds it too.
cargo build -p demcal-cli --bin demcal

# Doc tests first (nextest does not run them), so the suite's own summary is the last word.
cargo test --workspace --doc --quiet

if cargo nextest --version >/dev/null 2>&1; then
  cargo nextest run --workspace --no-fail-fast "$@"
else
  echo "cargo-nextest not found; using cargo test"
  cargo test --workspace --no-fail-fast "$@"
fi
