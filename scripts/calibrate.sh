#!/usr/bin/env bash
# The main job: the paper's whole calibration of ginseng soil, on this machine. Builds demcal and
# runs `demcal calibrate`: an in-process server on embedded SQLite (demcal-data/demcal.sqlite),
# local workers, the repose and slide Box–Behnken campaigns, their fits, optimum and verification
# runs, the field check, and the report in demcal-data/report/. Run it again to continue an
# interrupted calibration. Extra arguments go to `demcal calibrate` (`--preset tiny`, a file).
set -euo pipefail
cd "$(dirname "$0")/.."
command -v cargo >/dev/null 2>&1 || { echo "error: cargo is not installed; install a Rust toolchain (rustup) first" >&2; exit 1; }
cargo build --release --quiet -p demcal-cli --bin demcal
target_dir="${CARGO_TARGET_DIR:-target}"
exec "$target_dir/release/demcal" calibrate "$@"
