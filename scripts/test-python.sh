#!/usr/bin/env bash
# The Python package's tests (docs/python.md): checks the glue crate's format and lints,
# builds python/ with `pip install ./python` into a fresh virtual environment (the
# release wheel, as users get it; its build cache is python/target), with pytest, numpy
# and pogema, and runs python/tests/. The CLI
# comparison uses target/debug/mapf-drive, which `cargo test` leaves behind (built here
# if missing). A suite that collects no tests (pytest's exit code 5) fails. Under
# CI=true a missing tool or solver fails the tests instead of skipping them.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
started=$SECONDS
python=${PYTHON:-python3}
command -v "$python" >/dev/null \
  || { echo "test-python.sh: $python not found (set PYTHON to a Python >= 3.9)" >&2; exit 1; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
if ! "$python" -m venv "$work/venv" 2>/dev/null; then
  # Debian ships venv's pip apart (python3-venv); install it as install-solvers.sh does.
  command -v apt-get >/dev/null \
    || { echo "test-python.sh: $python -m venv failed and there is no apt-get: install venv" >&2; exit 1; }
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq python3-venv >/dev/null
  rm -rf "$work/venv"
  "$python" -m venv "$work/venv"
fi
# The glue crate is its own workspace (python/Cargo.toml): format and lint it here.
(cd python && cargo fmt --check && cargo clippy --locked --all-targets -- -D warnings)
pip=("$work/venv/bin/python" -m pip --disable-pip-version-check)
"${pip[@]}" install --quiet ./python pytest numpy pogema hypothesis
# Where cargo builds: $CARGO_TARGET_DIR if set (relative to the root), else target/.
target="${CARGO_TARGET_DIR:-target}"
[[ $target == /* ]] || target="$root/$target"
[ -x "$target/debug/mapf-drive" ] || cargo build --locked --bin mapf-drive
export MAPF_DRIVE="$target/debug/mapf-drive"
rc=0
# From the root, not python/: there the source folder mapf_sat/ (without the compiled
# module) would shadow the installed package.
"$work/venv/bin/pytest" python/tests -q -p no:cacheprovider -rs "$@" || rc=$?
if [ "$rc" -eq 5 ]; then
  echo "test-python.sh: pytest collected no tests" >&2
  exit 1
fi
echo "test-python.sh: pytest exit $rc after $((SECONDS - started)) s" >&2
exit "$rc"
