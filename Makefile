# Two entry points: `make serve` (install, then start the service) and `make test`.
VENV ?= .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed
SUDO := $(shell [ "$$(id -u)" = 0 ] || echo sudo)

.PHONY: install serve test lint bench system-deps docs

$(STAMP): pyproject.toml
	test -x $(PY) || python3 -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[dev]'
	touch $(STAMP)

install: $(STAMP)

# Debian packages the tests need: nginx, for the load-balanced topology test; chromium and
# its driver, for the playground's test in a real browser.
system-deps:
	@command -v nginx >/dev/null 2>&1 || [ -x /usr/sbin/nginx ] || { \
		$(SUDO) apt-get update -qq && \
		DEBIAN_FRONTEND=noninteractive $(SUDO) apt-get install -y -qq nginx >/dev/null; }
	@{ [ -x /usr/bin/chromium ] && [ -x /usr/bin/chromedriver ]; } || { \
		$(SUDO) apt-get update -qq && \
		DEBIAN_FRONTEND=noninteractive $(SUDO) apt-get install -y -qq chromium \
		chromium-driver >/dev/null; }

serve: $(STAMP)
	$(VENV)/bin/gesto serve

test: $(STAMP) system-deps
	$(VENV)/bin/ruff check .
	$(PY) -m pytest -q

lint: $(STAMP)
	$(VENV)/bin/ruff check .

bench: $(STAMP) system-deps
	$(PY) bench/robots_bench.py
	$(PY) bench/planning_bench.py
	$(PY) bench/generative_bench.py
	$(PY) bench/service_bench.py
	$(PY) bench/scale_bench.py

docs: $(STAMP)
	$(VENV)/bin/mkdocs serve -a localhost:8001
