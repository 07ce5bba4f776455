# Quick start: `make run` and `make test` each create .venv and install mdgpu into it when needed.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.mdgpu-installed

.PHONY: run test test-fast clean-venv

$(STAMP): pyproject.toml
	@test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q -e '.[test]'
	@touch $(STAMP)

run: $(STAMP)
	$(VENV)/bin/mdgpu run inputs/in.lj

# The whole suite (what CI runs), spread over the machine's cores by pytest-xdist.
# pytest exits 5 when it collects no tests; that is not a failure of the suite.
TEST_JOBS ?= auto
test: $(STAMP)
	$(PY) -m pytest -q -n $(TEST_JOBS) $(PYTEST_ARGS); rc=$$?; if [ $$rc -eq 5 ]; then exit 0; else exit $$rc; fi

# The fast tier for development: no CUDA-simulator subprocesses, no slow tests, no notebooks.
test-fast: $(STAMP)
	$(PY) -m pytest -q -n $(TEST_JOBS) -o addopts= -m "not slow and not cudasim" tests $(PYTEST_ARGS); rc=$$?; if [ $$rc -eq 5 ]; then exit 0; else exit $$rc; fi

clean-venv:
	rm -rf $(VENV)

.PHONY: validate
validate: $(STAMP)
	$(PY) -m validation
