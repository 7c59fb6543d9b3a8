# The two commands of the README:
#   make paper  build the package into .venv and run the main job: the paper
#               reproduction at quick size (out/paper/report.html)
#   make test   cargo tests of the core, then pytest against a freshly built
#               wheel installed into a fresh virtual environment
PYTHON ?= python3
VENV := .venv
TESTVENV := .venv-test
THREADS ?= 2

.PHONY: paper demo test cargo-test wheel pytest bench presets clean

$(VENV)/.ready: pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(VENV)/bin/pip install -q --upgrade pip
	$(VENV)/bin/pip install -q "maturin>=1.5,<2"
	touch $@

$(VENV)/.installed: $(VENV)/.ready $(shell find crates python -type f \( -name '*.rs' -o -name '*.py' -o -name '*.toml' \)) Cargo.toml pyproject.toml
	$(VENV)/bin/pip install -q .
	touch $@

paper: $(VENV)/.installed
	$(VENV)/bin/pebbledem paper --quick --out out/paper

demo: $(VENV)/.installed
	$(VENV)/bin/pebbledem demo --out out/demo --threads $(THREADS)

# libtest has no per-test time limit: a hang fails the target after 25 minutes
# (a clean build and the tests take about 3) instead of holding CI to its limit.
cargo-test:
	timeout -k 30 1500 cargo test --release --workspace

wheel: $(VENV)/.ready
	rm -rf dist
	$(VENV)/bin/maturin build --release --out dist

pytest: wheel
	rm -rf $(TESTVENV)
	$(PYTHON) -m venv $(TESTVENV)
	$(TESTVENV)/bin/pip install -q --upgrade pip
	$(TESTVENV)/bin/pip install -q "$$(ls dist/pebbledem-*.whl)[test]"
	# Real public LAS files for the field-log tests: lasio's own examples
	# (MIT), from its source distribution on PyPI.
	$(TESTVENV)/bin/pip download -q --no-binary :all: --no-deps "lasio==0.31" -d $(TESTVENV)/lasio-sdist
	# A test that hangs (a deadlock in native code included) fails after ten
	# minutes with every thread's stack (pytest-timeout, a [test] extra).
	# Two pytest workers (pytest-xdist, a [test] extra): most tests keep one core
	# busy, so one process left the other core idle for most of the suite.
	PEBBLEDEM_LASIO_SDIST="$$(ls $(TESTVENV)/lasio-sdist/lasio-*.tar.gz)" $(TESTVENV)/bin/pytest -n 2 --dist worksteal --timeout=600 --timeout-method=thread

test: cargo-test pytest

# Regenerates the shipped calibrated presets (paper Table 1 targets, then the
# interface to paper Fig. 8); about 10 minutes each on two cores, 25 for the interface. Commit python/pebbledem/data/*.toml after.
presets: $(VENV)/.installed
	$(VENV)/bin/pebbledem calibrate --target sandstone --out out/cal-sandstone
	$(VENV)/bin/pebbledem calibrate --target gravel --out out/cal-gravel
	cp out/cal-sandstone/sandstone-calibrated.toml out/cal-gravel/gravel-calibrated.toml python/pebbledem/data/
	cp out/cal-sandstone/history.json python/pebbledem/data/sandstone-calibrated.history.json
	cp out/cal-gravel/history.json python/pebbledem/data/gravel-calibrated.history.json
	cp out/cal-sandstone/calibration.json python/pebbledem/data/sandstone-calibrated.calibration.json
	cp out/cal-gravel/calibration.json python/pebbledem/data/gravel-calibrated.calibration.json
	# The tough sandstone (Table 1 and K_Ic 0.78 MPa sqrt(m), softening bonds) from the calibrated one, in two
	# steps: the toughness fit on rock 1 gives G_f (about 20 minutes), then UCS, E and nu are fitted again as
	# the mean of rocks 1-5 with that G_f held (about 15 minutes).
	$(VENV)/bin/pebbledem calibrate --target sandstone-tough --out out/cal-tough-k
	printf '[target]\nname = "sandstone-tough"\nucs_mpa = 33.1\nyoungs_modulus_gpa = 8.25\npoisson_ratio = 0.33\nstart = "out/cal-tough-k/sandstone-tough.toml:sandstone-tough"\ngf_j_per_m2 = %s\n' \
	  "$$($(VENV)/bin/python -c "import json; print(repr(json.load(open('out/cal-tough-k/calibration.json'))['toughness']['gf_j_per_m2']))")" \
	  > out/cal-tough-k/mean-target.toml
	$(VENV)/bin/pebbledem calibrate --target out/cal-tough-k/mean-target.toml --verify-seeds 1 2 3 4 5 --out out/cal-tough
	cp out/cal-tough/sandstone-tough.toml python/pebbledem/data/
	cp out/cal-tough/history.json python/pebbledem/data/sandstone-tough.history.json
	cp out/cal-tough/calibration.json python/pebbledem/data/sandstone-tough.calibration.json
	# The interface last: it is calibrated between the two presets above (about 25 minutes).
	$(VENV)/bin/pebbledem calibrate --target interface --out out/cal-interface
	cp out/cal-interface/interface-calibrated.toml python/pebbledem/data/
	cp out/cal-interface/history.json python/pebbledem/data/interface-calibrated.history.json
	cp out/cal-interface/calibration.json python/pebbledem/data/interface-calibrated.calibration.json

bench: $(VENV)/.installed
	$(VENV)/bin/python benches/jobs/engine.py

clean:
	rm -rf target dist $(VENV) $(TESTVENV) out
