# Two entry points: `make serve` (install, then start the service) and `make test`.
#
# What is installed is requirements.lock: every direct and transitive dependency at one
# version, each file checked against its SHA-256. pyproject.toml keeps the compatible ranges;
# `make lock` resolves them again (keeping every pin that still fits), `make lock-upgrade` to
# the newest releases they allow; then `make test` says what the upgrade changed.
VENV ?= .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed
LOCK := requirements.lock
# bash: PIPESTATUS, for pip's own exit status under the filter of this machine's pip.conf noise.
SHELL := /bin/bash
SUDO := $(shell [ "$$(id -u)" = 0 ] || echo sudo)
PIP_COMPILE := CUSTOM_COMPILE_COMMAND="make lock" $(VENV)/bin/pip-compile --quiet \
	--generate-hashes --allow-unsafe --strip-extras --no-emit-index-url --no-emit-find-links

.PHONY: install serve test lint bench system-deps docs lock lock-upgrade

$(STAMP): $(LOCK) pyproject.toml
	test -x $(PY) || python3 -m venv $(VENV)
	@echo "installing the $$(grep -c '^[a-z]' $(LOCK)) packages of $(LOCK) into $(VENV)" \
		"(about 2 minutes with a warm cache, longer when they are downloaded)"
	$(PY) -m pip install --disable-pip-version-check --progress-bar on --require-hashes \
		--no-deps -r $(LOCK) 2>&1 | grep --line-buffered -v '^WARNING: Location'; \
		exit $${PIPESTATUS[0]}
	$(PY) -m pip install --quiet --disable-pip-version-check --no-deps \
		--no-build-isolation --editable .
	$(PY) -m pip check
	touch $(STAMP)

install: $(STAMP)

# The lock, from pyproject.toml's ranges: requirements.lock holds everything (the service,
# the tests, the docs, the lock's own tool); requirements-serve.lock, the service's part of
# it at the same versions, is what the Docker image installs.
lock: $(STAMP)
	$(PIP_COMPILE) $(UPGRADE) --extra dev --output-file $(LOCK) pyproject.toml
	$(PIP_COMPILE) --constraint $(LOCK) --output-file requirements-serve.lock pyproject.toml
	$(PY) tests/lockfile.py --changes

lock-upgrade:
	$(MAKE) lock UPGRADE=--upgrade

# Debian packages the tests need: nginx, for the load-balanced topology test; chromium and
# its driver, for the playground's test in a real browser.
system-deps:
	@command -v nginx >/dev/null 2>&1 || [ -x /usr/sbin/nginx ] || { \
		echo "installing Debian's nginx (for the load-balancer test)"; \
		$(SUDO) apt-get update -qq && \
		DEBIAN_FRONTEND=noninteractive $(SUDO) apt-get install -y -qq nginx >/dev/null; }
	@{ [ -x /usr/bin/chromium ] && [ -x /usr/bin/chromedriver ]; } || { \
		echo "installing Debian's chromium and chromium-driver (for the playground's test)"; \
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
	$(PY) -m bench.robots_bench
	$(PY) -m bench.planning_bench
	$(PY) -m bench.generative_bench
	$(PY) -m bench.service_bench
	$(PY) -m bench.scale_bench

docs: $(STAMP)
	$(VENV)/bin/mkdocs serve -a localhost:8001
