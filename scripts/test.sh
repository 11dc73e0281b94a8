#!/usr/bin/env bash
# The test command (README, .ci/run): installs the SAT solvers and tools the tests run
# and starts a one-node Slurm (scripts/slurm-local.sh), then
# checks formatting and lints and runs every test, then lints the optional `cadical`
# feature (the embedded CaDiCaL, which needs g++) and runs the tests that use it
# (certify, and the engine on the incremental CaDiCaL). Under
# CI=true a test whose solver is missing fails instead of skipping.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-solvers.sh
# A one-node Slurm for the mapf-batch job-array test, stopped whichever way this ends.
slurm_dir=$(mktemp -d)
trap 'bash scripts/slurm-local.sh stop "$slurm_dir"; rm -rf "$slurm_dir"' EXIT
# `eval "$(...)"` would go on when start fails (eval of nothing succeeds): fail here.
slurm_env=$(bash scripts/slurm-local.sh start "$slurm_dir") \
  || { echo "test.sh: the one-node Slurm did not start (its message is above)" >&2; exit 1; }
eval "$slurm_env"
cargo fmt --all -- --check
cargo clippy --all-targets --locked -- -D warnings
cargo test --locked
cargo clippy --all-targets --locked --features cadical -- -D warnings
cargo test --locked --features cadical --test tests -- certify cadical
bash scripts/test-python.sh
