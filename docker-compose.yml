# Several replicas of the gesto API behind nginx. Scale with
#   docker compose up -d --scale api=4
# The same image runs under any orchestrator: one container per replica, health-checked on
# /readyz, behind any load balancer that retries failed requests on another replica.
services:
  api:
    build: .
    image: gesto:0.1.0
    environment:
      GESTO_WORKERS: "2"
      # Required: the published port is public. Comma-separated keys.
      GESTO_API_KEYS: ${GESTO_API_KEYS:?set GESTO_API_KEYS to one or more comma-separated API keys}
      GESTO_REQUEST_TIMEOUT: "120"
      # Every connection comes from the balancer, which caps connections per client itself.
      GESTO_MAX_CLIENT_CONNECTIONS: "0"
    expose:
      - "8000"
    deploy:
      replicas: 3
      restart_policy:
        condition: on-failure
    restart: unless-stopped
    healthcheck:
      test: ["CMD", "python", "-c", "import sys, urllib.request; sys.exit(urllib.request.urlopen('http://127.0.0.1:8000/readyz', timeout=2).status != 200)"]
      interval: 10s
      timeout: 3s
      start_period: 40s
      retries: 3

  lb:
    image: nginx:1.28-alpine  # `resolve` in upstream blocks needs 1.27.3 or later
    ports:
      - "8080:80"
    volumes:
      - ./deploy/nginx/nginx.conf:/etc/nginx/nginx.conf:ro
      - ./deploy/nginx/gesto-proxy.conf:/etc/nginx/gesto-proxy.conf:ro
      - ./deploy/nginx/gesto-server.conf:/etc/nginx/gesto-server.conf:ro
    depends_on:
      api:
        condition: service_healthy
    restart: unless-stopped
    healthcheck:
      test: ["CMD", "wget", "-qO-", "http://127.0.0.1/healthz"]
      interval: 10s
      timeout: 3s
      retries: 3
