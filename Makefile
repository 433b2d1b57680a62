# One virtual environment, .venv, holds everything; every target uses it.
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed

.PHONY: venv test test-fast demo bench validate study clean

venv: $(STAMP)

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[ros,plot,test,view,studies]'
	touch $(STAMP)

test: venv
	$(VENV)/bin/chute compile --quiet
	$(PY) -m pytest -q

test-fast: venv
	$(VENV)/bin/chute compile --quiet
	$(PY) -m pytest -q -m "not slow"

demo: venv
	$(VENV)/bin/chute demo

bench: venv
	$(PY) bench/run.py
	$(PY) bench/graph_floor.py
	$(PY) bench/elastic.py --skip-convergence
	$(PY) bench/canopy.py
	$(PY) bench/sensors.py
	$(PY) bench/opening.py

# The report's question (docs/studies.md): riser length and canopy diameter of the main
# cluster, the least 99 % impact speed subject to tilt, riser load and stability.
STUDY_OUT ?= runs/study_main_cluster
study: venv
	$(VENV)/bin/chute optimize config/cases/main_vertical_wind.yaml \
	    --vary riser.length_m:10:40 --vary parachute.nominal_diameter_m:36:44 \
	    --minimize impact_speed_mps --robust 0.99 \
	    --dispersions config/dispersions/srb_main.yaml --runs 100 \
	    --subject-to "impact_tilt_deg<=15" --subject-to "max_riser_tension_N<=1.02e6" \
	    --subject-to "max(long_period_margin_per_s)<=0" \
	    --popsize 5 --maxiter 5 --local-evals 15 --seed 0 --out $(STUDY_OUT) --resume

validate: venv
	$(VENV)/bin/chute validate --out docs/validation.md

clean:
	rm -rf $(VENV) build *.egg-info .pytest_cache
