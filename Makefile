# imgnav: `make demo` runs the main job on a sample run, `make test` runs every check.
# Both create the virtual environment (.venv) themselves when it is missing.

PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed-stamp
SAMPLE := sample_runs/lab-teach.mcap
export PYTHONHASHSEED := 0
# one thread pool per process: OpenBLAS/OpenMP pools fight on small machines
export OMP_NUM_THREADS := 1
export OPENBLAS_NUM_THREADS := 1

.PHONY: floor-model install test lint typecheck contracts pytest demo bench sample-runs pictures m07-fig7 clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[dev]'
	touch $(STAMP)

install: $(STAMP)

lint: $(STAMP)
	$(BIN)/ruff check imgnav cli tests benchmarks sample_runs docs training

typecheck: $(STAMP)
	$(BIN)/mypy

contracts: $(STAMP)
	$(BIN)/lint-imports

# two worker processes (the CI machine's 2 cores); a test file stays on one worker, so its
# module fixtures (maps built from the sample runs) are built once
pytest: $(STAMP)
	$(BIN)/pytest -q -n 2 --dist loadfile

test: lint typecheck contracts pytest

# the sample runs are committed; this regenerates them bit for bit from fixed seeds
sample-runs: $(STAMP)
	$(BIN)/python sample_runs/make_sample_runs.py

# the main job end to end on the sample runs (about 2-3 minutes on 2 cores): map lab-teach, localise
# lab-query on it, plan between the two nodes farthest apart (19 and 41 of that map), explore the
# simulated lab, then one HTML report of it all: out/demo/index.html (it also shows what the earlier
# demo steps printed: segmentation, horizons, their scores and the relative-pose scores)
DEMO := out/demo
demo: $(STAMP)
	mkdir -p $(DEMO)
	$(BIN)/imgnav sim worlds
	$(BIN)/imgnav session info $(SAMPLE)
	$(BIN)/imgnav graph build $(SAMPLE) -o $(DEMO)/lab-teach.h5
	$(BIN)/imgnav eval localise $(DEMO)/lab-teach.h5 sample_runs/lab-query.mcap --sequence
	$(BIN)/imgnav plan $(DEMO)/lab-teach.h5 --from 19 --to 41 --png $(DEMO)/lab-teach-route.png
	$(BIN)/imgnav explore --sim lab --max-stops 30 -o $(DEMO)/explore.h5
	$(BIN)/imgnav report $(SAMPLE) $(DEMO)/lab-teach.h5 sample_runs/lab-query.mcap $(DEMO)/explore.h5 -o $(DEMO)
	@echo "report: $(DEMO)/index.html"

pictures: $(STAMP)
	$(BIN)/python docs/make_pictures.py
	mkdir -p out
	$(BIN)/imgnav graph build sample_runs/lab-teach.mcap -o out/lab-teach.h5
	$(BIN)/imgnav graph inspect out/lab-teach.h5 --png docs/images/lab-teach-graph.png --node 20
	$(BIN)/imgnav plan out/lab-teach.h5 --from 0 --to 22 --png docs/images/lab-teach-route.png
	$(BIN)/imgnav localise out/lab-teach.h5 sample_runs/lab-query.mcap --png out/localise > /dev/null
	cp out/localise/0010-pano3.png docs/images/localise-match.png

bench: $(STAMP)
	$(BIN)/python benchmarks/run.py

# the learned floor model (docs/floor-model.md): renders randomised simulator rooms, fine-tunes
# EfficientNet-Lite0 on them, exports imgnav/perception/models/floor.onnx and writes the model card.
# Its own venv with torch (a large wheel), never installed by `make test` or `make demo`.
# About 20 minutes on 2 cores; FLOOR_EPOCHS / FLOOR_TRAIN shrink it for a quick check.
TRAIN_VENV  := .venv-train
TRAIN_STAMP := $(TRAIN_VENV)/.installed-stamp
FLOOR_DATA  ?= out/floor-data
FLOOR_TRAIN ?= 8000
FLOOR_VAL   ?= 600
FLOOR_EPOCHS ?= 6
FLOOR_MODEL ?= imgnav/perception/models/floor.onnx
$(TRAIN_STAMP): pyproject.toml
	$(PYTHON) -m venv $(TRAIN_VENV)
	$(TRAIN_VENV)/bin/python -m pip install --quiet --upgrade pip
	$(TRAIN_VENV)/bin/python -m pip install --quiet -e '.[train]'
	touch $(TRAIN_STAMP)

floor-model: $(TRAIN_STAMP) $(STAMP)
	$(TRAIN_VENV)/bin/python training/floor/make_data.py --split val --count $(FLOOR_VAL) -o $(FLOOR_DATA)
	$(TRAIN_VENV)/bin/python training/floor/make_data.py --split train --count $(FLOOR_TRAIN) -o $(FLOOR_DATA)
	$(TRAIN_VENV)/bin/python -W ignore training/floor/train.py --data $(FLOOR_DATA) --epochs $(FLOOR_EPOCHS) \
		--threads 2 -o $(FLOOR_MODEL)
	$(BIN)/python training/floor/make_refs.py
	$(BIN)/python training/floor/model_card.py --model $(FLOOR_MODEL) -o docs/floor-model.md

clean:
	rm -rf $(VENV) build *.egg-info .mypy_cache .ruff_cache .pytest_cache

# [M07] Fig. 7: vertices and edges of the incremental view graph against time, from a 100-stop random walk
m07-fig7: $(STAMP)
	mkdir -p out docs/images
	$(BIN)/imgnav sim record aibo-arena --steps 100 --seed 4 -o out/arena-walk.mcap
	$(BIN)/imgnav graph build out/arena-walk.mcap --builder incremental -o out/arena-walk.h5
	$(BIN)/imgnav graph inspect out/arena-walk.h5 --growth-png docs/images/m07-fig7.png --png docs/images/arena-view-graph.png
