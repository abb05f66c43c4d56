# Two commands do all the set-up: `make demo` and `make test` create .venv when missing.
SHELL := /bin/bash
PYTHON ?= python3
VENV ?= .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

.PHONY: venv test demo bench train-demo sample-bags clean

venv: $(STAMP)

$(STAMP): requirements.txt setup.py
	@test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -r requirements.txt
	$(PY) -m pip install --quiet --no-deps --no-build-isolation -e .
	@touch $(STAMP)

test: venv
	$(PY) -m pytest -q test

demo: venv
	$(PY) -m occ_forecast_ros.demo --out demo_out

bench: venv
	$(PY) bench/run.py --out bench/results.json

# Regenerates the bundled simulated bags (deterministic by seed: same bytes every time).
# VLP-16 at 600 firings per revolution keeps both bags near 35 MB with zstd mcap chunks.
SIM_BAG_ARGS := --sensor vlp16 --azimuth-count 600 --rate 10 --overwrite --quiet
sample-bags: venv
	$(PY) -m occ_forecast_ros.cli simulate --seed 0 --duration 40 --out bags/sim_train.mcap $(SIM_BAG_ARGS)
	$(PY) -m occ_forecast_ros.cli simulate --seed 1 --duration 15 --out bags/sim_heldout.mcap $(SIM_BAG_ARGS)

# Trains the shipped CPU checkpoint on the bundled training bag (about 30 min on 2 cores;
# the last 10% of the drive is validation), then exports its weights (float16) to
# models/cpu-1s.pt. Rerunning resumes runs/train-demo/checkpoint.pt if it exists.
train-demo: venv
	$(PY) -m occ_forecast_ros.cli train --preset cpu-1s --val-fraction 0.1 --threads 2 \
		--checkpoint-every 50 --resume --out runs/train-demo bags/sim_train.mcap
	$(PY) -m occ_forecast_ros.checkpoint export runs/train-demo/model.pt models/cpu-1s.pt

clean:
	rm -rf $(VENV) build install log demo_out .pytest_cache
