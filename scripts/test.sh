#!/usr/bin/env bash
# The test command (README, .ci/run): installs the SAT solvers the tests run, then
# checks formatting and lints and runs every test, then lints the optional `cadical`
# feature (the embedded CaDiCaL, which needs g++) and runs the tests that use it. Under
# CI=true a test whose solver is missing fails instead of skipping.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-solvers.sh
cargo fmt --all -- --check
cargo clippy --all-targets --locked -- -D warnings
cargo test --locked
cargo clippy --all-targets --locked --features cadical -- -D warnings
cargo test --locked --features cadical --test tests certify
