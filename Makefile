# Every target sets up what it needs: `make demo` and `make test` work on a fresh clone
# with only python3 and cargo installed.

PYTHON3 ?= python3
VENV    := .venv
PY      := $(VENV)/bin/python
STAMP   := $(VENV)/.requirements-dev.installed
DEMO_PART    := examples/bracket.json
DEMO_GRASP   := --finger v2 --finger e5:0.5 --finger e8:0.5 --mu 0.3
DEMO_PICTURE := build/demo/bracket.svg

.PHONY: venv build chromium demo test test-full bench clean distclean

venv: $(STAMP)

# Re-run pip only when the pins change; the stamp records that they are installed.
$(STAMP): requirements-dev.txt
	test -x $(PY) || $(PYTHON3) -m venv $(VENV)
	$(PY) -m pip install --quiet --disable-pip-version-check -r requirements-dev.txt
	touch $@

# Release profile everywhere (here and in `test`) so the core is compiled once.
build: venv
	VIRTUAL_ENV=$(CURDIR)/$(VENV) $(VENV)/bin/maturin develop --release -q

demo: build
	$(VENV)/bin/immobilize info $(DEMO_PART)
	$(VENV)/bin/immobilize check $(DEMO_PART) $(DEMO_GRASP)
	$(VENV)/bin/immobilize check $(DEMO_PART) $(DEMO_GRASP) --json
	mkdir -p $(dir $(DEMO_PICTURE))
	$(VENV)/bin/immobilize plot $(DEMO_PART) $(DEMO_GRASP) -o $(DEMO_PICTURE)
	@echo "picture of the grasp: $(CURDIR)/$(DEMO_PICTURE)"
	$(VENV)/bin/immobilize enumerate $(DEMO_PART) --kind all --mu 0.3 --count
	$(VENV)/bin/immobilize enumerate $(DEMO_PART) --kind force --mu 0.3 -o $(dir $(DEMO_PICTURE))force.jsonl
	$(VENV)/bin/immobilize plot $(DEMO_PART) --grasps $(dir $(DEMO_PICTURE))force.jsonl --top 6 \
	  -o $(dir $(DEMO_PICTURE))force-grasps.svg
	@echo "the first six force-closure grasps: $(CURDIR)/$(dir $(DEMO_PICTURE))force-grasps.svg"
	$(VENV)/bin/immobilize enumerate $(DEMO_PART) --kind second-order -o $(dir $(DEMO_PICTURE))second-order.jsonl
	$(VENV)/bin/immobilize plot $(DEMO_PART) --grasps $(dir $(DEMO_PICTURE))second-order.jsonl --top 6 \
	  -o $(dir $(DEMO_PICTURE))second-order-grasps.svg
	@echo "the first six second-order grasps: $(CURDIR)/$(dir $(DEMO_PICTURE))second-order-grasps.svg"
	$(VENV)/bin/immobilize enumerate $(DEMO_PART) --rank margin --top 3 --count
	$(VENV)/bin/immobilize regions $(DEMO_PART) --epsilon 4 --count \
	  --plot $(dir $(DEMO_PICTURE))robust-grasps.svg --top 6
	@echo "the six most robust grasps and their intervals: $(CURDIR)/$(dir $(DEMO_PICTURE))robust-grasps.svg"

# The browser test (tests/test_report_browser.py) opens report.html in Debian's chromium.
# Installed once (about 30 s); a machine that has it skips this. Needs root and apt, as
# here and in CI.
chromium:
	@command -v chromium >/dev/null 2>&1 || { \
	  echo "installing Debian's chromium for the browser test"; \
	  apt-get update -q && \
	  DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends chromium; }

test: build chromium
	cargo test --release --workspace
	$(PY) -m pytest -q

# `test` plus the fuzz suite (tests/fuzz) at a larger budget: 2000 examples per target
# instead of the 40 that `test` runs (the rest of the suite once, as in `test`).
test-full: build chromium
	cargo test --release --workspace
	$(PY) -m pytest -q --ignore=tests/fuzz
	FUZZ_EXAMPLES=2000 $(PY) -m pytest -q tests/fuzz

bench: build
	@if [ -x benchmarks/run.sh ]; then benchmarks/run.sh; \
	else echo "no benchmarks yet (benchmarks/run.sh does not exist)"; fi

clean:
	rm -rf build target .pytest_cache .hypothesis
	rm -f python/immobilize/_core*.so
	find python tests -name __pycache__ -type d -prune -exec rm -rf {} + 2>/dev/null || true

distclean: clean
	rm -rf $(VENV)
