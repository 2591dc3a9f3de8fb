#!/usr/bin/env bash
# Makes the book's figures (docs/src/figures/*.svg) with the program itself, from the
# repository's own scenarios and roads: run it from anywhere after changing what they
# show (about a minute on two cores, after a release build).
#
#   bash docs/figures.sh
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet
trackdyn=target/release/trackdyn
figures=docs/src/figures
work=target/docs-figures
rm -rf "$work"
mkdir -p "$figures" "$work"

# A road: the class-E ISO 8608 road's spatial PSD against the class boundaries.
"$trackdyn" road roads/iso8608_e.ron --plot "$figures/road_iso8608_e.svg" > /dev/null

# A ride: the smoke ride's PSD, FRF with its modal lines, and the road's PSD in time.
"$trackdyn" run scenarios/smoke_short.ron --out "$work" --quiet
"$trackdyn" ride-report "$work/smoke_short.mcap" --plot "$work/smoke_short" > /dev/null
for f in accel_z_psd frf road_psd_time; do
    cp "$work/smoke_short/$f.svg" "$figures/smoke_short_$f.svg"
done

# A study: the static tension sweep's upper-run modes against the tensioner force.
"$trackdyn" sweep scenarios/studies/static_tension_sweep.ron --out "$work/sweep" --quiet > /dev/null
for f in modes_vertical_s1 modes_vertical_s2; do
    cp "$work/sweep/$f.svg" "$figures/static_tension_sweep_$f.svg"
done
ls -l "$figures"
