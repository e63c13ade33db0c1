# gesto's HTTP service: the locked libraries (CPU build of torch), a non-root user, a health check.
FROM python:3.11-slim

ENV PIP_NO_CACHE_DIR=1 PIP_DISABLE_PIP_VERSION_CHECK=1 PYTHONUNBUFFERED=1
RUN useradd --create-home --uid 10001 gesto
WORKDIR /app

# The service's part of the lock, every file checked against its hash; torch's CPU build
# (torch==2.13.0+cpu) comes from PyTorch's CPU index (PyPI's default build is CUDA's).
COPY requirements-serve.lock ./
RUN pip install --require-hashes --no-deps -r requirements-serve.lock \
        --extra-index-url https://download.pytorch.org/whl/cpu
COPY pyproject.toml README.md ./
COPY gesto ./gesto
COPY robots ./robots
COPY planning ./planning
COPY generative ./generative
COPY service ./service
COPY cli ./cli
COPY experiment ./experiment
RUN pip install --no-deps --no-build-isolation . && pip check \
    && python -c "import gesto.service.app"

USER gesto
ENV GESTO_HOST=0.0.0.0 GESTO_PORT=8000 GESTO_WORKERS=2
EXPOSE 8000
HEALTHCHECK --interval=10s --timeout=3s --start-period=40s --retries=3 \
    CMD ["python", "-c", "import sys, urllib.request; sys.exit(urllib.request.urlopen('http://127.0.0.1:8000/readyz', timeout=2).status != 200)"]
CMD ["gesto", "serve"]
