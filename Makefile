# Two entry points: `make demo` (the main job) and `make test`. Both set up .venv/ first.
SHELL := /bin/bash
VENV := .venv
# python3.12 (or newer): on PATH, or from pyenv's versions when the shim has it disabled
PYTHON ?= $(shell for p in python3.12 python3.13; do $$p -c 'import sys; assert sys.version_info >= (3, 12)' 2>/dev/null && { echo $$p; exit; }; done; \
            ls -d $${PYENV_ROOT:-$$HOME/.pyenv}/versions/3.1[2-9]*/bin/python3 2>/dev/null | head -n 1)

.PHONY: setup demo test bench clean
setup: $(VENV)/.installed

$(VENV)/.installed: pyproject.toml
	@test -n "$(PYTHON)" || { echo "error: python >= 3.12 not found (set PYTHON=/path/to/python3.12)"; exit 1; }
	$(PYTHON) -m venv $(VENV)
	$(VENV)/bin/python -m pip install --quiet --upgrade pip
	$(VENV)/bin/python -m pip install --quiet -e '.[test,fem]'
	@touch $@

demo: setup
	$(VENV)/bin/axonbeading reproduce --quick --out results

# two workers on the two cores (tests sharing an expensive result stay on one: xdist groups), one BLAS thread each
test: setup
	OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 MKL_NUM_THREADS=1 $(VENV)/bin/python -m pytest -q -n 2 --dist loadgroup

bench: setup
	$(VENV)/bin/python benchmarks/bench_linear.py

clean:
	rm -rf $(VENV) results
