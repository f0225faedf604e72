#!/usr/bin/env bash
# One round of the peer benchmark, side by side: for each size, `demcal bench --sizes N` and the
# peers' LIGGGHTS run of the same case (`run.sh bench` in the peers' folder), one right after the
# other, then a Markdown table of total particle-steps per second, LIGGGHTS / demcal (ratio), as
# the README gives it. This machine's speed drifts from hour to hour, so only figures measured
# next to each other compare; run two rounds with the order swapped (`--first`).
#
#   scripts/bench-peers.sh [--peers DIR] [--sizes "5000 20000 80000"] [--first demcal|liggghts]
#                          [--out DIR]
#
# --peers: the folder with the peers' run.sh (default ../shared/bench/peers beside the checkout,
# or $DEMCAL_PEERS). --out: where each run's output is kept (default a new temporary folder).
# Needs the Debian packages liggghts and openmpi-bin, and python3 with numpy (the peers' case
# generator). Builds demcal in release mode first.
set -euo pipefail
cd "$(dirname "$0")/.."

peers="${DEMCAL_PEERS:-../shared/bench/peers}"
sizes="5000 20000 80000"
first=demcal
out=""
while [ $# -gt 0 ]; do
  case "$1" in
    --peers|--sizes|--first|--out)
      [ $# -ge 2 ] || { echo "bench-peers: $1 needs a value (see --help)" >&2; exit 2; } ;;
  esac
  case "$1" in
    --peers) peers="$2"; shift 2 ;;
    --sizes) sizes="$2"; shift 2 ;;
    --first) first="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    -h|--help) sed -n '2,14p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "bench-peers: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
case "$first" in
  demcal|liggghts) ;;
  *) echo "bench-peers: --first must be demcal or liggghts, not '$first'" >&2; exit 2 ;;
esac
if [ ! -f "$peers/run.sh" ]; then
  echo "bench-peers: no run.sh in '$peers' (give the peers' folder with --peers)" >&2
  exit 2
fi
command -v liggghts > /dev/null || { echo "bench-peers: liggghts is not installed (apt-get install -y liggghts openmpi-bin)" >&2; exit 2; }
peers="$(cd "$peers" && pwd)"
out="${out:-$(mktemp -d -t demcal-bench-peers.XXXXXX)}"
mkdir -p "$out"

cargo build --release --quiet --bin demcal
demcal="$PWD/target/release/demcal"
if [ -n "${CARGO_TARGET_DIR:-}" ]; then demcal="$CARGO_TARGET_DIR/release/demcal"; fi

run_demcal() {  # N
  echo "demcal bench --sizes $1" >&2
  "$demcal" bench --sizes "$1" --csv "$out/demcal_$1.csv" > "$out/demcal_$1.txt"
}
run_liggghts() {  # N
  echo "LIGGGHTS, $1 spheres" >&2
  (cd "$peers" && SIZES="$1" REPEAT=1 PEERS=liggghts bash run.sh bench) > "$out/liggghts_$1.txt" 2>&1
}

for n in $sizes; do
  if [ "$first" = demcal ]; then run_demcal "$n"; run_liggghts "$n"; else run_liggghts "$n"; run_demcal "$n"; fi
done

# demcal's CSV: n,threads,...,total_psteps (column 9). The peers' rows:
# tag,peer,N,np,...,pstep_per_s_total (column 14).
echo
echo "| N | threads/ranks | LIGGGHTS / demcal, M particle-steps/s (ratio) |"
echo "|---|---|---|"
for n in $sizes; do
  for t in 1 2; do
    d=$(awk -F, -v t="$t" 'NR > 1 && $2 == t { print $9 }' "$out/demcal_$n.csv")
    l=$(awk -F, -v n="$n" -v t="$t" '$1 ~ /^bench_liggghts_/ && $3 == n && $4 == t { print $14 }' "$out/liggghts_$n.txt" | tail -1)
    if [ -z "$d" ] || [ -z "$l" ]; then
      echo "| $n | $t | missing (see $out) |"
    else
      awk -v n="$n" -v t="$t" -v d="$d" -v l="$l" \
        'BEGIN { printf "| %d | %d | %.2f / %.2f (%.2f) |\n", n, t, l / 1e6, d / 1e6, d / l }'
    fi
  done
done
echo
echo "Each run's output: $out" >&2
