# Development tasks for symlabel_ros. Everything runs in a local venv (.venv) that holds
# ROS 2 from PyPI wheels, CPU torch and this package (editable install).

SHELL := bash
.SHELLFLAGS := -eu -o pipefail -c

PYTHON ?= python3
VENV := .venv
VENV_ABS := $(abspath $(VENV))
BIN := $(VENV)/bin
DATA ?= ../shared/data/cmu_mocap

# The environment every ROS-facing command runs in: DDS discovery stays on this host,
# ament_index_python finds the packages installed in the venv (ours included).
ROS_ENV := ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST \
	AMENT_PREFIX_PATH=$(VENV_ABS) \
	RMW_IMPLEMENTATION=rmw_fastrtps_cpp \
	PYTHONUNBUFFERED=1

# pip repeats a harmless "Location ... is ignored" warning for every package.
PIP := $(BIN)/pip --disable-pip-version-check
PIP_FILTER := { grep -v 'is ignored' || true; }

STAMP := $(VENV)/.installed
# The package is installed editable, so Python sources are used in place. Editable installs
# leave out data_files, so install_data copies them (setup.py's list: package.xml, ament
# resource marker, launch, config, models) into .venv/share; a change to them re-runs this.
# The editable install also compiles symlabel_ros/gru_loops.c in place; an edit re-runs it.
INSTALL_INPUTS := requirements.txt setup.py setup.cfg package.xml resource/symlabel_ros \
	symlabel_ros/gru_loops.c \
	launch config symlabel_ros/models \
	$(wildcard launch/*.launch.py config/* symlabel_ros/models/*.pt)

.PHONY: venv test demo bench train eval model-card lint clean distclean

venv: $(STAMP)

$(STAMP): $(INSTALL_INPUTS)
	@test -x $(BIN)/python || { echo "creating $(VENV)"; $(PYTHON) -m venv $(VENV); }
	@echo "installing requirements into $(VENV) (the first time takes a few minutes)"
	$(PIP) install -q -r requirements.txt 2>&1 | $(PIP_FILTER)
	rm -f symlabel_ros/_gru_loops*.so  # a failed build must not leave an old one in use
	$(PIP) install -q --no-deps -e . 2>&1 | $(PIP_FILTER)
	@$(BIN)/python -c 'from symlabel_ros import gru_loops; gru_loops.library_path() or print( \
		"warning: symlabel_ros/gru_loops.c was not compiled (no C compiler?): forecasts run " \
		"their GRU loops in numpy, about half as fast")'
	rm -rf $(VENV)/share/symlabel_ros
	$(BIN)/python -W ignore setup.py -q install_data --install-dir $(VENV_ABS)
	@touch $@

test: venv
	$(ROS_ENV) $(BIN)/python -m pytest test -q

lint: venv
	$(ROS_ENV) $(BIN)/python -m pytest -q test/test_flake8.py test/test_pep257.py \
		test/test_copyright.py

demo: venv
	$(ROS_ENV) $(BIN)/symlabel_demo

bench: venv
	$(ROS_ENV) $(BIN)/symlabel_bench

# The bundled model and its ablation without labels, side by side (one core each).
train: venv
	$(ROS_ENV) $(BIN)/symlabel_train --config config/train.yaml & main=$$!; \
	$(ROS_ENV) $(BIN)/symlabel_train --config config/train_no_labels.yaml & ablation=$$!; \
	wait $$main && wait $$ablation

eval: venv
	@mkdir -p results
	$(ROS_ENV) $(BIN)/symlabel_eval --data $(DATA) --split test \
		--model symlabel_ros/models/default.pt --ablation symlabel_ros/models/no_labels.pt \
		--json results/eval.json --markdown results/eval.md \
		--plot results/eval_errors.png --examples results/eval_examples.png
	$(ROS_ENV) $(BIN)/symlabel_eval --data $(DATA) --split test --protocol long \
		--model symlabel_ros/models/default.pt --ablation symlabel_ros/models/no_labels.pt \
		--json results/eval_long.json --markdown results/eval_long.md

model-card: venv
	$(ROS_ENV) $(BIN)/python -m symlabel_ros.model_card --data $(DATA) \
		--eval-json results/eval.json --long-json results/eval_long.json \
		--output symlabel_ros/models/MODEL_CARD.md

# Generated files; the venv stays (see distclean).
clean:
	rm -rf build install log .pytest_cache *.egg-info
	find . -path ./$(VENV) -prune -o -name __pycache__ -type d -prune -exec rm -rf {} +

distclean: clean
	rm -rf $(VENV) symlabel_ros/_gru_loops*.so
