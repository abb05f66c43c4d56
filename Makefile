# Two commands do all the set-up: `make demo` and `make test` create .venv when missing.
SHELL := /bin/bash
PYTHON ?= python3
VENV ?= .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed
TF2_STAMP := $(VENV)/.tf2_msgs
TF2_SRC := interfaces/tf2_msgs
TF2_BUILD := $(VENV)/build/tf2_msgs

.PHONY: venv test demo bench gpu-check train-demo int8 train-drives heldout-drives sample-bags real-drive real-forms clean

venv: $(TF2_STAMP)

$(STAMP): requirements.txt setup.py
	@test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -r requirements.txt
	$(PY) -m pip install --quiet --no-deps --no-build-isolation -e .
	@touch $(STAMP)

# tf2_msgs/msg/TFMessage has no wheel: generate it from interfaces/tf2_msgs into the venv
# (venv as install prefix: the ROS wheels' start-up hook then finds its libraries, so no
# run-time variables are needed). Skipped where a ROS install already provides tf2_msgs.
$(TF2_STAMP): $(STAMP) $(TF2_SRC)/CMakeLists.txt $(TF2_SRC)/package.xml $(TF2_SRC)/msg/TFMessage.msg
	@if $(PY) -c "import sys, tf2_msgs.msg; sys.exit(tf2_msgs.__file__.startswith('$(abspath $(VENV))'))" 2>/dev/null; then \
		echo "tf2_msgs comes from the ROS install; not building it"; \
	else \
		mkdir -p $(TF2_BUILD); export AMENT_PREFIX_PATH="$(abspath $(VENV))" PATH="$(abspath $(VENV))/bin:$$PATH"; \
		cmake -S $(TF2_SRC) -B $(TF2_BUILD) -DCMAKE_INSTALL_PREFIX="$(abspath $(VENV))" \
			-DPython3_EXECUTABLE="$(abspath $(PY))" -DBUILD_TESTING=OFF > $(TF2_BUILD).log 2>&1 \
		&& cmake --build $(TF2_BUILD) -j2 >> $(TF2_BUILD).log 2>&1 \
		&& cmake --install $(TF2_BUILD) >> $(TF2_BUILD).log 2>&1 \
		|| { tail -40 $(TF2_BUILD).log; echo "building tf2_msgs failed (log: $(TF2_BUILD).log)"; exit 1; }; \
		$(PY) -c "from tf2_msgs.msg import TFMessage" || exit 1; \
	fi
	@touch $(TF2_STAMP)

# Two workers (pytest-xdist): the suite waits on DDS and child processes about half its
# time, so two at once take 10 minutes instead of 16 here. Whole files per worker keep a
# module's fixtures (converted bags) made once; conftest.py gives each worker its own ROS
# domains. The 25 slowest tests close the log.
test: venv
	$(PY) -m pytest -q -n 2 --dist loadfile --durations=25 test

demo: venv
	$(PY) -m occ_forecast_ros.cli demo --out demo_out

bench: venv
	$(PY) bench/run.py --out bench/results.json

# The GPU check (BENCHMARKS.md "GPU check"): needs a CUDA GPU. On a machine whose own
# Python has CUDA PyTorch and numba, `make gpu-check PY=python3` uses that one instead.
gpu-check: $(if $(filter $(VENV)/bin/python,$(PY)),venv)
	$(PY) bench/gpu_check.py --out bench/gpu_results.json

# Regenerates the bundled simulated bags (deterministic by seed: same bytes every time).
# VLP-16 at 600 firings per revolution keeps both bags near 35 MB with zstd mcap chunks.
SIM_BAG_ARGS := --sensor vlp16 --azimuth-count 600 --rate 10 --overwrite --quiet
sample-bags: venv
	$(PY) -m occ_forecast_ros.cli simulate --seed 0 --duration 40 --out bags/sim_train.mcap $(SIM_BAG_ARGS)
	$(PY) -m occ_forecast_ros.cli simulate --seed 1 --duration 15 --out bags/sim_heldout.mcap $(SIM_BAG_ARGS)

# Training drives of the shipped CPU checkpoints: mixed-world drives (fields, car parks,
# parks, water, slopes, sparse to dense traffic; docs/simulator.md), each with its own
# LiDAR model, mounting height, yaw and tilt drawn from the seed, deterministic by seed.
TRAIN_SEEDS := 100 101 102 103 104 105 106 107 108 109 110 111 112 113 114 115
DRIVE_ARGS := --world mixed --duration 12 --sensor random --mount-height random \
	--mount-yaw-deg random --mount-tilt-deg random --azimuth-count 600 --overwrite --quiet
DRIVES := runs/drives

# Two at a time: a simulation keeps one core busy, and each drive's bytes depend only on
# its seed.
train-drives: venv
	@mkdir -p $(DRIVES)/train
	printf '%s\n' $(TRAIN_SEEDS) | xargs -P 2 -I SEED $(PY) -m occ_forecast_ros.cli simulate \
		--seed SEED --out $(DRIVES)/train/mixed_SEED.mcap $(DRIVE_ARGS)

# Held-out drives of other seeds and sensors (evaluation only, never trained on).
heldout-drives: venv
	@mkdir -p $(DRIVES)/heldout
	$(PY) -m occ_forecast_ros.cli simulate --seed 900 --world mixed --duration 15 --sensor os1-64 \
		--mount-height 1.2 --mount-yaw-deg 90 --azimuth-count 600 --overwrite --quiet \
		--out $(DRIVES)/heldout/mixed_900_os1-64.mcap
	$(PY) -m occ_forecast_ros.cli simulate --seed 901 --world mixed --duration 15 --sensor hdl32e \
		--mount-height 2.0 --mount-tilt-deg 5 --azimuth-count 600 --overwrite --quiet \
		--out $(DRIVES)/heldout/mixed_901_hdl32e.mcap

# Trains the shipped CPU checkpoints (cpu-1s, then cpu-2hz-1s) on the mixed-world drives
# and the bundled street-world bag, every 2nd sample window (the last 10% of each drive is
# validation), and exports their weights (float16) with their training curves to models/:
# 23-31 minutes on 2 cores (BENCHMARKS.md "Learning"). One after the other on 2 threads,
# as the shipped ones were trained: both at once on 2 threads each ended no sooner, and on
# 1 thread each gave other, weaker weights. Rerunning resumes runs/train-*/.
TRAIN_ARGS := --val-fraction 0.1 --stride 2 --threads 2 --checkpoint-every 50 --resume
train-demo: train-drives
	for preset in cpu-1s cpu-2hz-1s; do \
		$(PY) -m occ_forecast_ros.cli train --preset $$preset $(TRAIN_ARGS) --out runs/train-$$preset \
			$(DRIVES)/train bags/sim_train.mcap || exit 1; \
		$(PY) -m occ_forecast_ros.cli export runs/train-$$preset/model.pt models/$$preset.pt \
			|| exit 1; \
		cp runs/train-$$preset/training_curves.png models/$$preset.training_curves.png; \
	done
	$(MAKE) int8

# Each shipped checkpoint's int8 network (models/<preset>.int8/, occ-forecast quantize),
# calibrated on the bundled training bag: what the node times at start-up beside fp32,
# instead of calibrating int8 on its first sweeps. Seconds each.
int8: venv
	for preset in cpu-1s cpu-2hz-1s; do \
		$(PY) -m occ_forecast_ros.cli quantize --checkpoint models/$$preset.pt bags/sim_train.mcap \
			|| exit 1; \
	done

clean:
	rm -rf $(VENV) build install log demo_out .pytest_cache

# The real-drive recipe (tools/real_drive.py) on the 100 KITTI sweeps of ../shared/data:
# convert with LiDAR odometry, score cpu-1s on sweeps 60-99, fine-tune on 0-59 beside the
# simulated drives it was trained on (`make train-drives` first, where they are missing),
# score again. Everything goes to runs/real-drive/ (ignored: the data's licence is
# non-commercial, so nothing made from it is committed).
REAL_DRIVE_SCANS ?= ../shared/data/kitti_raw_drive_pcd
REAL_FAST_SCANS ?= ../shared/data/kitti_raw_drive_fast_pcd
real-drive: venv
	$(foreach s,$(TRAIN_SEEDS),test -f $(DRIVES)/train/mixed_$(s).mcap &&) true \
		|| $(MAKE) train-drives
	$(PY) tools/real_drive.py --scans $(REAL_DRIVE_SCANS) --out runs/real-drive \
		--beside $(DRIVES)/train bags/sim_train.mcap

# The shipped checkpoints on the real drive's test sweeps in every form real logs come in
# (tools/real_forms.py): 10 Hz as recorded and 2 Hz keyframes, each as they are, thinned to
# about 13k returns and with base_link at the LiDAR facing backwards; and a second, faster
# drive (REAL_FAST_SCANS) at 10 Hz. AGAINST=report.json
# of an earlier run gates on it: a checkpoint worse there by more than 2 % fails.
real-forms: venv
	$(PY) tools/real_forms.py --scans $(REAL_DRIVE_SCANS) --fast-scans $(REAL_FAST_SCANS) \
		--out runs/real-forms \
		$(if $(AGAINST),--against $(AGAINST))
