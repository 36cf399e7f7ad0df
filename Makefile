# Two entry points (README quick-start): `make demo` and `make test`.
# Each sets up .venv idempotently: CPU torch first (an unpinned torch pulls a CUDA build), then xmorph.
PY      ?= python3
VENV    ?= .venv
BIN     := $(VENV)/bin
STAMP   := $(VENV)/.xmorph-installed
export MUJOCO_GL ?= egl
export WANDB_MODE ?= offline

.PHONY: setup demo test bench clean

setup: $(STAMP)

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PY) -m venv $(VENV)
	$(BIN)/pip install -q --disable-pip-version-check torch==2.13.0
	$(BIN)/pip install -q --disable-pip-version-check -e '.[dev]'
	touch $(STAMP)

demo: $(STAMP)
	$(BIN)/xmorph demo --out out/demo

test: $(STAMP)
	$(BIN)/python -m pytest -n 2 -q

bench: $(STAMP)
	$(BIN)/xmorph bench fk --robot go2 --batch 4096

clean:
	rm -rf out .pytest_cache
