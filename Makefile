# Two commands do the whole set-up on a fresh machine (Python 3.11+, gcc, cmake):
#   make study   -> creates .venv, runs the main job (trace + report)
#   make test    -> creates .venv, runs the test suite
PY ?= python3
VENV := .venv
BIN := $(VENV)/bin

.PHONY: setup study test bench export-examples clean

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
	$(BIN)/python bench/subsystem_overhead.py
	$(BIN)/python bench/export_overhead.py
	$(BIN)/python bench/accelerated.py

# the paper's RAC-AFC controller as an FMU, and the all-FMU robot as an SSP (build outputs)
export-examples: setup
	$(BIN)/cosim fmu export diagrams/paper/subsystems/rac_afc.yaml -o build/rac_afc.fmu --force
	$(BIN)/cosim ssp export diagrams/fmu/robot_all_fmu.yaml -o build/robot.ssp --force

clean:
	rm -rf $(VENV) traces reports
