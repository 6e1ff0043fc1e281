# Everything goes into .venv (Python) and target/ (Rust); nothing is
# installed outside the repository.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
DEPS := $(VENV)/.deps-installed
TEST_DEPS := $(VENV)/.test-deps-installed
BUILT := $(VENV)/.pam-built
RUST_SOURCES := $(shell find crates -name '*.rs' -o -name Cargo.toml) Cargo.toml pyproject.toml

.PHONY: demo test setup build rust-test bench-smoke firmware-test py-test stubtest bench bench-dynamics instructions lint clean

setup: $(DEPS)

$(DEPS): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet "maturin>=1.7,<2" "numpy>=1.24" "matplotlib>=3.7" "scipy>=1.11"
	touch $@

# The test extras (pyproject.toml): pytest, Hypothesis, mypy's stubtest and
# Pinocchio, the serial chain's second oracle, pandas for Run.to_pandas and
# sweep frames, tqdm and dask.distributed for sweeps, python-control (the
# `control` extra: pam.lti, pam.linearize). Only the tests need them.
$(TEST_DEPS): $(DEPS)
	$(PY) -m pip install --quiet "pytest>=7" "hypothesis>=6" "mypy>=1.8" "pin>=3" "pandas>=2" \
		"tqdm>=4.60" "dask[distributed]>=2024.1" "control>=0.10"
	touch $@

build: $(BUILT)

$(BUILT): $(DEPS) $(RUST_SOURCES)
	VIRTUAL_ENV=$(abspath $(VENV)) $(VENV)/bin/maturin develop --release --quiet
	touch $@

## Runs the flagship scenario (seed 000 Fig. 8), prints its figures, writes out/fig8.png.
demo: build
	$(PY) -m pam fig8 --out out/fig8.png

## Cargo tests, every bench once, the firmware proof, pytest and the stub check.
test: build rust-test bench-smoke firmware-test py-test stubtest

rust-test:
	cargo test -p pam-core --release

# Every criterion bench once (`--test`): its set-up and its checks run, so
# `cargo bench` cannot rot between measurements; no timing.
bench-smoke:
	cargo bench -q -p pam-core -- --test

firmware-test:
	bash firmware/run.sh

py-test: build $(TEST_DEPS)
	$(PY) -m pytest tests

stubtest: build $(TEST_DEPS)
	$(PY) -m mypy.stubtest pam._pam

bench: build
	cargo bench -p pam-core --bench ticks --bench adaptive --bench dynamics --bench task
	$(PY) benches/compare.py
	$(MAKE) bench-dynamics

## Instructions per call of the chain dynamics, pam vs Pinocchio vs MuJoCo
## (valgrind; MuJoCo is installed into .venv here only, never for `make test`).
bench-dynamics: build
	command -v valgrind >/dev/null || (apt-get update -qq && apt-get install -y -qq valgrind)
	$(PY) -m pip install --quiet "mujoco>=3"
	$(PY) benches/callgrind_dynamics.py

## Instructions per tick of every loop against its floor program, and per
## adaptive sample and simulated second (valgrind callgrind, the n/2n
## difference; docs/performance.md). Never part of `make test`.
instructions: $(DEPS)
	command -v valgrind >/dev/null || (apt-get update -qq && apt-get install -y -qq valgrind)
	$(PY) benches/instructions.py

lint:
	cargo fmt --all -- --check
	cargo clippy --workspace --all-targets -- -D warnings

clean:
	rm -rf $(VENV) target firmware/target out
