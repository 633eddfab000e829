# Two commands on a fresh machine: `make demo` and `make test`. Both create or reuse .venv.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
# The CPU build of torch (a wheel already on this machine's disk); an unpinned torch would pull
# a multi-GB CUDA build. Only this install step pins it; the package itself asks for a range.
TORCH_PIN ?= torch==2.13.0
STAMP := $(VENV)/.installed
# Debian's chromium for the viewer's browser test: Playwright (the dev extra) drives this binary and
# never downloads a browser. Installed only when missing; as root directly, otherwise with sudo.
CHROMIUM := /usr/bin/chromium
SUDO := $(shell [ "$$(id -u)" = 0 ] || echo sudo)

.PHONY: demo test test-slow lint venv clean

venv: $(STAMP)

$(STAMP): pyproject.toml Makefile
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet "$(TORCH_PIN)"
	$(BIN)/python -m pip install --quiet -e ".[dev,bench,ray]"
	touch $(STAMP)

# A whole task in the simulator: the paper's tight-shelf instruction compiled into a behaviour
# tree, then run (perception, retargeted demonstrations, motion planning, replanning).
demo: $(STAMP)
	mkdir -p build
	$(BIN)/delta-bt compile "Place the beaker from the shelf onto the coaster." --scene config/scenes/tight_shelf.yaml -o build/demo_tree.yaml
	$(BIN)/delta-bt run build/demo_tree.yaml

# ruff, then the layer contracts (import-linter, pyproject.toml): the robot side never imports the simulator.
lint: $(STAMP)
	$(BIN)/ruff check delta_bt tests
	$(BIN)/lint-imports

$(CHROMIUM):
	$(SUDO) apt-get update -qq
	$(SUDO) env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium

test: lint $(CHROMIUM)
	$(BIN)/python -m pytest -q

# The slow set (marked slow, left out of `make test`): the instruction corpus's sample run whole on
# the simulated robot, about six minutes on two cores. CI runs it after `make test`.
test-slow: $(STAMP)
	$(BIN)/python -m pytest -q -m slow

clean:
	rm -rf $(VENV)
