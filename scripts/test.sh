#!/usr/bin/env bash
# Runs every test of the project: packages the FMU, runs the Rust test suite (model core,
# integrators, FMI C API in-process, packaged-FMU import), then the FMPy checks in Python.
# Needs: cargo; python3 with the packages of requirements-test.txt (VENV, default .venv;
# created and filled first, since it also holds ziglang and cargo-zigbuild, which the
# packager uses to build the shipped .so against glibc 2.17); libclang-dev for the `fmi`
# importer crate. `.ci/run` installs all of it.
# WHEELRAIL_ZIG=1 (CI) makes packaging fail without zig; when zig is found the shipped FMUs
# must pass tests/portability.rs (WHEELRAIL_REQUIRE_PORTABLE=1).
set -euo pipefail
cd "$(dirname "$0")/.."
VENV=${VENV:-.venv}
# Property tests draw from a fixed seed so that a run is reproducible; set another seed (or
# edit this line) to explore further.
export PROPTEST_RNG_SEED=${PROPTEST_RNG_SEED:-20261213}

echo "== Python venv ($VENV): requirements-test.txt (FMPy, pytest, ziglang, cargo-zigbuild, ...)"
if [ ! -x "$VENV/bin/python" ]; then
  python3 -m venv "$VENV"
fi
"$VENV/bin/pip" install -q --disable-pip-version-check -r requirements-test.txt
# The venv's bin/ first: cargo-zigbuild, and the python3 whose ziglang package is zig.
export PATH="$(cd "$VENV/bin" && pwd):$PATH"
if [ "${WHEELRAIL_ZIG:-}" != 0 ] && command -v cargo-zigbuild >/dev/null \
   && { command -v zig >/dev/null || python3 -m ziglang version >/dev/null 2>&1; }; then
  echo "cargo-zigbuild $(cargo-zigbuild --version | awk '{print $2}'), zig $(zig version 2>/dev/null || python3 -m ziglang version): shipped FMUs built for glibc 2.17"
  export WHEELRAIL_REQUIRE_PORTABLE=${WHEELRAIL_REQUIRE_PORTABLE:-1}
fi

echo "== main job: packaging target/fmu/WheelRail.fmu, default run into results/"
cargo fmu run

echo "== packaging target/fmu/Vehicle.fmu (the coupling partner)"
cargo fmu --vehicle

echo "== Rust tests"
cargo test --workspace --release

echo "== Rust example through the rust-fmi importer"
cargo run --release -q --example fmi_importer

echo "== Rust co-simulation of Vehicle.fmu + WheelRail.fmu through the rust-fmi importer"
cargo run --release -q --example cosim_rust

echo "== Python tests (FMPy)"
WHEELRAIL_FMU="$PWD/target/fmu/WheelRail.fmu" "$VENV/bin/python" -m pytest -q tests/python
