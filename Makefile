# Two commands do the whole set-up on a fresh machine (Python 3.11+, gcc, cmake):
#   make study   -> creates .venv, runs the main job (trace + report)
#   make test    -> creates .venv, runs the test suite
PY ?= python3
VENV := .venv
BIN := $(VENV)/bin

.PHONY: setup study test bench clean

$(BIN)/cosim: pyproject.toml
	$(PY) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[test,report]'
	touch $(BIN)/cosim

setup: $(BIN)/cosim

study: setup
	$(BIN)/cosim run diagrams/roundabout_rac_afc_kf.yaml -o traces/roundabout_rac_afc_kf.mcap
	$(BIN)/cosim report -o reports/paper --roundabout traces/roundabout_rac_afc_kf.mcap

test: setup
	$(BIN)/python -m pytest -n 2 -q

bench: setup
	$(BIN)/python bench/engine_overhead.py
	$(BIN)/python bench/robot_blocks.py
	$(BIN)/python bench/fmu_overhead.py
	$(BIN)/python bench/planner_compare.py

clean:
	rm -rf $(VENV) traces reports
