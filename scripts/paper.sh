#!/usr/bin/env bash
# The paper's calibration statistics, end to end on its own simulation tables (Tables 3 and 4):
# check the designs, fit the quadratic models with the full Design-Expert ANOVA, and find the
# soil–soil and soil–steel parameters that hit the measured repose angle (35.5°) and sliding
# angle (31.5°), with the solution sets that show which parameters the tests actually determine.
set -euo pipefail
cd "$(dirname "$0")/.."
command -v cargo >/dev/null 2>&1 || { echo "error: cargo is not installed; install a Rust toolchain (rustup) first" >&2; exit 1; }
cargo build --release --quiet -p demcal-cli --bin demcal
target_dir="${CARGO_TARGET_DIR:-target}"
demcal="$target_dir/release/demcal"
t3=tests/data/table3_repose_bbd.csv
t4=tests/data/table4_slide_bbd.csv

banner() { printf '\n==== %s ====\n\n' "$1"; }

banner "Table 3: soil–soil repose-angle design"
"$demcal" design check "$t3"
banner "Table 4: soil–Q235 steel sliding-angle design"
"$demcal" design check "$t4"

banner "Repose angle Y1: quadratic fit (Eq. 13, Table 5)"
"$demcal" fit "$t3" --response repose_angle_deg
banner "Sliding angle Y2: quadratic fit (Eq. 14, Table 5)"
"$demcal" fit "$t4" --response sliding_angle_deg

banner "Soil–soil parameters for the measured repose angle 35.5° (Table 6)"
"$demcal" optimize "$t3" --response repose_angle_deg --target 35.5
banner "Soil–steel parameters for the measured sliding angle 31.5° (Table 6)"
"$demcal" optimize "$t4" --response sliding_angle_deg --target 31.5

banner "The paper's chosen soil–soil set (Table 6) is on the 35.5° level set"
"$demcal" optimize "$t3" --response repose_angle_deg --target 35.5 --solutions 1 \
  --prefer surface_energy_J_m2=0.2,soil_soil_static_friction=0.596,soil_soil_rolling_friction=0.01,soil_soil_restitution=0.207
banner "The paper's chosen soil–steel set (Table 6) is on the 31.5° level set"
"$demcal" optimize "$t4" --response sliding_angle_deg --target 31.5 --solutions 1 \
  --prefer soil_steel_static_friction=0.589,soil_steel_rolling_friction=0.146,soil_steel_restitution=0.369
