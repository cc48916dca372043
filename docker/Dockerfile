# crashpulsed in a container: a build stage that runs the project's own
# `make deps build`, and a slim non-root runtime stage.  The base image is
# a build argument: debian:bookworm-slim where a registry is reachable, or
# the local base that `make docker-test` makes with debootstrap.
#   docker build -f docker/Dockerfile --build-arg BASE=debian:bookworm-slim .
ARG BASE=debian:bookworm-slim

FROM ${BASE} AS build
# So docker/test.sh can prune the stage's leftover image.
LABEL crashpulse-stage=build
ENV DEBIAN_FRONTEND=noninteractive
RUN apt-get update -qq && apt-get install -y -qq --no-install-recommends make \
    && rm -rf /var/lib/apt/lists/*
WORKDIR /src
COPY . .
# Objects from the host must not leak in: build from clean.
RUN rm -rf build build-asan && make deps && make build -j"$(nproc)" \
    && strip build/crashpulsed build/crashpulse
# The runtime packages are whatever the binaries link against, found
# here rather than listed by hand (the link line changes with the code).
RUN for lib in $(ldd build/crashpulsed build/crashpulse | awk '$2 == "=>" && $3 ~ /^\// {print $3}' | sort -u); do \
        dpkg -S "$lib" 2>/dev/null || dpkg -S "$(readlink -f "$lib")"; \
    done | cut -d: -f1 | sort -u > /runtime-packages && cat /runtime-packages

FROM ${BASE}
ENV DEBIAN_FRONTEND=noninteractive
COPY --from=build /runtime-packages /tmp/runtime-packages
RUN apt-get update -qq && apt-get install -y -qq --no-install-recommends \
        $(cat /tmp/runtime-packages) curl ca-certificates \
    && rm -rf /var/lib/apt/lists/* /tmp/runtime-packages \
    && useradd --system --uid 10001 --user-group --home-dir /var/lib/crashpulse \
        --shell /usr/sbin/nologin crashpulse \
    && mkdir -p /var/lib/crashpulse && chown crashpulse:crashpulse /var/lib/crashpulse
COPY --from=build /src/build/crashpulsed /src/build/crashpulse /usr/local/bin/
COPY --from=build /src/web /usr/local/share/crashpulse/web
USER crashpulse
WORKDIR /var/lib/crashpulse
VOLUME ["/var/lib/crashpulse"]
# Inside its own network namespace the daemon must listen on every
# interface to be reachable through a published port.
ENV CRASHPULSE_PORT=8080
EXPOSE 8080
HEALTHCHECK --interval=5s --timeout=3s --start-period=5s --retries=3 \
    CMD curl -fsS "http://127.0.0.1:${CRASHPULSE_PORT}/healthz" || exit 1
ENTRYPOINT ["crashpulsed"]
CMD ["--listen", "0.0.0.0:8080", "--db", "/var/lib/crashpulse/crashpulse.db", \
     "--web", "/usr/local/share/crashpulse/web"]
