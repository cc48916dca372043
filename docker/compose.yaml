# docker compose -f docker/compose.yaml up --build
# The API and web page on http://127.0.0.1:8080/, the database in the
# named volume crashpulse-data.  CRASHPULSE_BASE picks the base image
# (default debian:bookworm-slim; `make docker-test` makes a local one,
# crashpulse-base:bookworm, for machines without a registry).
services:
  crashpulsed:
    build:
      context: ..
      dockerfile: docker/Dockerfile
      args:
        BASE: ${CRASHPULSE_BASE:-debian:bookworm-slim}
    image: crashpulse:latest
    ports:
      - "127.0.0.1:8080:8080"
    volumes:
      - crashpulse-data:/var/lib/crashpulse
    restart: unless-stopped
    stop_signal: SIGTERM
    stop_grace_period: 30s

volumes:
  crashpulse-data: {}
