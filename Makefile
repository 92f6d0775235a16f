# Development tasks for symlabel_ros. Everything runs in a local venv (.venv) that holds
# ROS 2 from PyPI wheels, CPU torch and this package (editable install), and, where
# ../shared/ros2_wheels exists, launch, launch_testing and the ros2 command line.

SHELL := bash
.SHELLFLAGS := -eu -o pipefail -c

PYTHON ?= python3
VENV := .venv
VENV_ABS := $(abspath $(VENV))
BIN := $(VENV)/bin
DATA ?= ../shared/data/cmu_mocap
MODEL := symlabel_ros/models/default.pt
ABLATION := symlabel_ros/models/no_labels.pt

# The environment every ROS-facing command runs in: DDS discovery stays on this host,
# ament_index_python finds the packages installed in the venv (ours included).
ROS_ENV := ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST \
	AMENT_PREFIX_PATH=$(VENV_ABS) \
	RMW_IMPLEMENTATION=rmw_fastrtps_cpp \
	PYTHONUNBUFFERED=1

# pip repeats a harmless "Location ... is ignored" warning for every package.
PIP := $(BIN)/pip --disable-pip-version-check
PIP_FILTER := { grep -v 'is ignored' || true; }

# No registry carries launch, launch_testing or the ros2 CLI; this folder holds them as
# wheels (its README: installed without their metadata's dependencies, these instead; pytest
# below 9, pinned in requirements.txt; never PyPI's `lark`, which breaks the rosidl parser).
ROS2_WHEELS := ../shared/ros2_wheels
ROS2_WHEEL_FILES := $(wildcard $(ROS2_WHEELS)/*.whl)
ROS2_WHEEL_DEPS := osrf-pycommon pyyaml psutil netifaces argcomplete packaging catkin-pkg \
	importlib-metadata
# The wheels name ament_index_python, which the venv has as ros-ament-index-python.
ROS2_FILTER := { grep -v -e 'is ignored' -e 'requires ament_index_python' \
	-e "dependency resolver does not currently" || true; }
# Where ros2 run and launch_ros look for a package's executables (colcon puts them there).
LIBEXEC := $(VENV)/lib/symlabel_ros

STAMP := $(VENV)/.installed
# The package is installed editable, so Python sources are used in place. Editable installs
# leave out data_files, so install_data copies them (setup.py's list: package.xml, ament
# resource marker, launch, config, models) into .venv/share; a change to them re-runs this.
# The editable install also compiles symlabel_ros/engines/gru_loops.c in place; an edit re-runs it.
INSTALL_INPUTS := requirements.txt setup.py setup.cfg package.xml resource/symlabel_ros \
	symlabel_ros/engines/gru_loops.c \
	launch config symlabel_ros/models \
	$(wildcard launch/*.launch.py config/* symlabel_ros/models/*.pt) $(ROS2_WHEEL_FILES)

.PHONY: venv test colcon-test demo bench bench-compare soak train train-labels train-seed \
	train-seed-labels eval model-card \
	lint clean distclean

venv: $(STAMP)

$(STAMP): $(INSTALL_INPUTS)
	@test -x $(BIN)/python || { echo "creating $(VENV)"; $(PYTHON) -m venv $(VENV); }
	@echo "installing requirements into $(VENV) (the first time takes a few minutes)"
	$(PIP) install -q -r requirements.txt 2>&1 | $(PIP_FILTER)
ifneq ($(ROS2_WHEEL_FILES),)
	@echo "installing launch, launch_testing and the ros2 CLI from $(ROS2_WHEELS)"
	$(PIP) install -q --no-deps $(ROS2_WHEELS)/*.whl 2>&1 | $(ROS2_FILTER)
	$(PIP) install -q $(ROS2_WHEEL_DEPS) 2>&1 | $(ROS2_FILTER)
else
	@echo "note: no $(ROS2_WHEELS): the venv gets no ros2 CLI, launch or launch_testing" \
		"(a ROS 2 installation provides them; see README, Quick start)"
endif
	@echo "installing symlabel_ros (editable; compiles symlabel_ros/engines/gru_loops.c)"
	rm -f symlabel_ros/engines/_gru_loops*.so  # a failed build must not leave an old one in use
	$(PIP) install -q --no-deps -e . 2>&1 | $(PIP_FILTER)
	@$(BIN)/python -c 'from symlabel_ros.engines import gru_loops; gru_loops.library_path() or print( \
		"warning: symlabel_ros/engines/gru_loops.c was not compiled (no C compiler?): forecasts run " \
		"their GRU loops in numpy, about half as fast")'
	rm -rf $(VENV)/share/symlabel_ros
	$(BIN)/python -W ignore setup.py -q install_data --install-dir $(VENV_ABS)
	@# The console scripts, linked where colcon would install them (setup.cfg's
	@# install_scripts), so that ros2 run and ros2 launch find them.
	rm -rf $(LIBEXEC) && mkdir -p $(LIBEXEC)
	for script in $$($(BIN)/python -c 'from importlib.metadata import distribution; \
		print(*(e.name for e in distribution("symlabel_ros").entry_points \
		if e.group == "console_scripts"))'); do ln -s ../../bin/$$script $(LIBEXEC)/; done
	@echo "done: \`source setup.bash\` puts the symlabel_* commands (and ros2, where" \
		"installed) on PATH with the ROS environment of this venv"
	@touch $@

test: venv
	$(ROS_ENV) $(BIN)/python -m pytest test -q

# colcon build and colcon test as in a ROS 2 workspace (.colcon/ws, this repository linked
# into its src/), with colcon from PyPI installed into .venv on first use (its interpreter
# is the one whose packages and ROS libraries the build and the tests need): the suite
# runs from the colcon install, and colcon test-result counts it. (A hidden folder: the
# linters and the copyright test skip it.)
COLCON_WS := .colcon/ws

colcon-test: venv
	@$(BIN)/python -c 'import colcon_core' 2> /dev/null || { \
		echo "installing colcon (colcon-common-extensions) into $(VENV)"; \
		$(PIP) install -q colcon-common-extensions 2>&1 | $(ROS2_FILTER); }
	rm -rf $(COLCON_WS) && mkdir -p $(COLCON_WS)/src
	ln -s $(CURDIR) $(COLCON_WS)/src/symlabel_ros
	cd $(COLCON_WS) && $(ROS_ENV) $(VENV_ABS)/bin/colcon build --packages-select symlabel_ros
	cd $(COLCON_WS) && $(ROS_ENV) $(VENV_ABS)/bin/colcon test --packages-select symlabel_ros \
		--event-handlers console_cohesion+ && $(VENV_ABS)/bin/colcon test-result --verbose

lint: venv
	$(ROS_ENV) $(BIN)/python -m pytest -q test/test_flake8.py test/test_pep257.py \
		test/test_copyright.py

demo: venv
	$(ROS_ENV) $(BIN)/symlabel_demo

# The tracked report; a plain symlabel_bench writes bench_output/ instead. The predictor,
# the guard, the node (1, 4, 8 persons at 30 and 50 Hz, every output subscribed) and the
# accuracy beside them (each predictor case timed for at most 10 s): under 10 minutes
# on 2 cores.
bench: venv
	$(ROS_ENV) $(BIN)/symlabel_bench --max-case-seconds 10 --json results/benchmark.json \
		--markdown results/benchmark.md

# This checkout against revision BASE (default: the last commit), ROUNDS runs of each in
# turn: medians and ratios, which a loaded machine moves far less than it moves two
# benchmark runs minutes apart. SECTION=forecast (Predictor.forecast,
# bench_output/compare.json and .md) or node (the node end to end, compare_node.*).
BASE ?= HEAD
ROUNDS ?= 3
SECTION ?= forecast
bench-compare: venv
	$(ROS_ENV) $(BIN)/python -m symlabel_ros.bench.compare --baseline-rev $(BASE) \
		--rounds $(ROUNDS) --section $(SECTION) --data $(DATA)

# The node for SECONDS with PERSONS at once and id churn (one id replaced every 3 s),
# every output subscribed, sampled every 10 s: RSS, latency, forecast age, phantom
# persons, restarts, judged against issue 16's targets (results/soak.json and .md).
SECONDS ?= 600
PERSONS ?= 8
soak: venv
	$(ROS_ENV) $(BIN)/symlabel_bench --soak $(SECONDS) --persons $(PERSONS) \
		--json results/soak.json --markdown results/soak.md

# A labels model through its stages: every network (config/train.yaml), then its f_F
# trained again on top of it (stage label_forecaster, f_L and f_G frozen), then its f_G
# (stage pose_generator). $(1): the model file, $(2): the checkpoint folder, $(3): flags
# for every run. Each stage rewrites the file it starts from; symlabel_train makes the
# folders it writes into.
define train_labels
	$(ROS_ENV) $(BIN)/symlabel_train --config config/train.yaml --output $(1) \
	  --checkpoint $(2)/default.pt $(3) && \
	$(ROS_ENV) $(BIN)/symlabel_train --config config/train_label_forecaster.yaml \
	  --init $(1) --output $(1) --checkpoint $(2)/label_forecaster.pt $(3) && \
	$(ROS_ENV) $(BIN)/symlabel_train --config config/train_pose_generator.yaml \
	  --init $(1) --output $(1) --checkpoint $(2)/pose_generator.pt $(3)
endef

# Its ablation without labels through the same f_G stage (the same 12 epochs).
define train_ablation
	$(ROS_ENV) $(BIN)/symlabel_train --config config/train_no_labels.yaml --output $(1) \
	  --checkpoint $(2)/no_labels.pt $(3) && \
	$(ROS_ENV) $(BIN)/symlabel_train --config config/train_pose_generator.yaml \
	  --init $(1) --output $(1) --checkpoint $(2)/pose_generator_no_labels.pt $(3)
endef

# Both side by side (one core each). $(1): the labels model, $(2): the ablation, $(3): the
# checkpoint folder, $(4): flags for every run.
define train_pair
	($(call train_labels,$(1),$(3),$(4))) & main=$$!; \
	($(call train_ablation,$(2),$(3),$(4))) & ablation=$$!; \
	wait $$main && wait $$ablation
endef

# Extra symlabel_train flags for every run of train and train-seed (e.g. --resume).
TRAIN_FLAGS ?=

# The bundled model and its ablation.
train: venv
	$(call train_pair,$(MODEL),$(ABLATION),checkpoints,$(TRAIN_FLAGS))

# The bundled labels model alone (after a change its ablation does not see).
train-labels: venv
	$(call train_labels,$(MODEL),checkpoints,$(TRAIN_FLAGS))

# Another seed of both (seeds/SEED/, ignored by git), trained as the bundled pair, then
# scored on the test split into results/seeds/, which make model-card and
# symlabel_ros.evaluation.seeds compare with the bundled pair (seed 0).
SEED_DIR = seeds/$(SEED)
train-seed: venv
	@[[ "$(SEED)" =~ ^[0-9]+$$ ]] || { echo 'usage: make train-seed SEED=S (S: 1, 2, ...)'; exit 2; }
	$(call train_pair,$(SEED_DIR)/labels.pt,$(SEED_DIR)/no_labels.pt,checkpoints/seed$(SEED),\
	  --seed $(SEED) $(TRAIN_FLAGS))
	@mkdir -p results/seeds
	for protocol in strided long; do \
	  $(ROS_ENV) $(BIN)/symlabel_eval --data $(DATA) --split test --protocol $$protocol \
	    --methods symlabel,symlabel_no_labels --model $(SEED_DIR)/labels.pt \
	    --ablation $(SEED_DIR)/no_labels.pt --json results/seeds/seed$(SEED)_$$protocol.json; \
	done

# The labels model of seed SEED alone, trained again (after a change the ablation does
# not see: its f_G has no label input), then scored on the test split beside the
# ablation's scores of results/seeds/ (symlabel_eval --keep).
train-seed-labels: venv
	@[[ "$(SEED)" =~ ^[0-9]+$$ ]] || { echo 'usage: make train-seed-labels SEED=S (S: 1, 2, ...)'; exit 2; }
	@for protocol in strided long; do [[ -f results/seeds/seed$(SEED)_$$protocol.json ]] || { \
	  echo "results/seeds/seed$(SEED)_$$protocol.json is missing: make train-seed SEED=$(SEED)"; \
	  exit 2; }; done
	$(call train_labels,$(SEED_DIR)/labels.pt,checkpoints/seed$(SEED),--seed $(SEED) $(TRAIN_FLAGS))
	for protocol in strided long; do \
	  $(ROS_ENV) $(BIN)/symlabel_eval --data $(DATA) --split test --protocol $$protocol \
	    --methods symlabel --model $(SEED_DIR)/labels.pt \
	    --keep results/seeds/seed$(SEED)_$$protocol.json \
	    --json results/seeds/seed$(SEED)_$$protocol.json; \
	done

# The strided and long reports also score the labels oracle (the model's f_G fed the true
# future labels): how much better label forecasts could take the poses.
EVAL_METHODS := symlabel,symlabel_no_labels,zero_velocity,constant_velocity,symlabel_true_labels
eval: venv
	@mkdir -p results
	$(ROS_ENV) $(BIN)/symlabel_eval --data $(DATA) --split test \
		--model $(MODEL) --ablation $(ABLATION) --methods $(EVAL_METHODS) \
		--json results/eval.json --markdown results/eval.md \
		--plot results/eval_errors.png --examples results/eval_examples.png
	$(ROS_ENV) $(BIN)/symlabel_eval --data $(DATA) --split test --protocol long \
		--model $(MODEL) --ablation $(ABLATION) --methods $(EVAL_METHODS) \
		--json results/eval_long.json --markdown results/eval_long.md
	$(ROS_ENV) $(BIN)/symlabel_eval --data $(DATA) --split test --protocol robust \
		--model $(MODEL) --ablation $(ABLATION) \
		--json results/eval_robust.json --markdown results/eval_robust.md
	$(ROS_ENV) $(BIN)/symlabel_eval --data $(DATA) --split test --protocol collision \
		--model $(MODEL) --ablation $(ABLATION) \
		--json results/eval_collision.json --markdown results/eval_collision.md

model-card: venv
	$(ROS_ENV) $(BIN)/python -m symlabel_ros.model_card --data $(DATA) \
		--eval-json results/eval.json --long-json results/eval_long.json \
		--robust-json results/eval_robust.json --seeds results/eval.json results/eval_long.json \
		$(wildcard results/seeds/*.json) \
		--warmup-runs $(wildcard results/warmup/*.json) \
		--cluster-runs $(wildcard results/clusters/*.json) \
		--output symlabel_ros/models/MODEL_CARD.md

# Generated files; the venv stays (see distclean).
clean:
	rm -rf build install log .pytest_cache *.egg-info .colcon
	find . -path ./$(VENV) -prune -o -name __pycache__ -type d -prune -exec rm -rf {} +

distclean: clean
	rm -rf $(VENV) symlabel_ros/engines/_gru_loops*.so
