#!/usr/bin/env bash
# make docker-test: build the image on a local Debian base and check the
# container.  No image registry is reachable here, so the base is made
# with debootstrap --variant=minbase from the Debian mirror of this
# machine's apt sources (docker/mirror.sh) and `docker import`ed once as
# crashpulse-base:bookworm.  The build uses --network host (apt inside the
# build stage talks to the same mirror); the container runs with
# --network host on a free loopback port, so every request stays on
# 127.0.0.1.  Exit 0 all checks passed, 1 a check failed, 3 dockerd
# cannot be started on this machine (said plainly on stdout).
set -u
cd "$(dirname "$0")/.."
BASE_IMAGE=${CRASHPULSE_BASE:-crashpulse-base:bookworm}
IMAGE=crashpulse:test
NAME=crashpulse-test-$$
VOLUME=crashpulse-test-$$
passed=0 failed=0
check() { # description, command...
	local what=$1; shift
	if "$@"; then passed=$((passed + 1)); echo "ok   $what"
	else failed=$((failed + 1)); echo "FAIL $what"; fi
}
finish() {
	docker rm -f "$NAME" >/dev/null 2>&1
	docker volume rm "$VOLUME" >/dev/null 2>&1
	docker image prune -f --filter label=crashpulse-stage=build >/dev/null 2>&1
	echo "$passed passed, $failed failed"
	[ "$failed" = 0 ] && exit 0 || exit 1
}

need=""
command -v dockerd >/dev/null || need="$need docker.io"
command -v debootstrap >/dev/null || need="$need debootstrap"
command -v curl >/dev/null || need="$need curl"
if [ -n "$need" ]; then
	echo "docker-test: installing$need"
	SUDO=""; [ "$(id -u)" = 0 ] || SUDO=sudo
	$SUDO apt-get update -qq && DEBIAN_FRONTEND=noninteractive \
		$SUDO apt-get install -y -qq --no-install-recommends $need >/dev/null
fi

if ! docker info >/dev/null 2>&1; then
	if command -v dockerd >/dev/null && [ "$(id -u)" = 0 ]; then
		echo "docker-test: starting dockerd (log in /tmp/crashpulse-dockerd.log)"
		(setsid dockerd >/tmp/crashpulse-dockerd.log 2>&1 &)
		for _ in $(seq 60); do docker info >/dev/null 2>&1 && break; sleep 1; done
	fi
	if ! docker info >/dev/null 2>&1; then
		echo "docker-test: SKIPPED: dockerd cannot be started on this machine:"
		tail -n 5 /tmp/crashpulse-dockerd.log 2>/dev/null | sed 's/^/  /'
		exit 3
	fi
fi

if ! docker image inspect "$BASE_IMAGE" >/dev/null 2>&1; then
	mirror=$(docker/mirror.sh) || { echo "FAIL no bookworm mirror in the apt sources"; exit 1; }
	root=$(mktemp -d /tmp/crashpulse-base.XXXXXX)
	echo "docker-test: debootstrap --variant=minbase bookworm from the apt sources' mirror"
	if ! debootstrap --variant=minbase bookworm "$root" "$mirror" >"$root.log" 2>&1; then
		tail -n 20 "$root.log"; rm -rf "$root" "$root.log"
		echo "FAIL debootstrap"; exit 1
	fi
	tar -C "$root" -c . | docker import - "$BASE_IMAGE" >/dev/null
	rm -rf "$root" "$root.log"
fi
check "base image $BASE_IMAGE" docker image inspect "$BASE_IMAGE" -f '{{.Id}}' >/dev/null

# The context is the work tree without build output, dependencies or git.
echo "docker-test: docker build (log in /tmp/crashpulse-docker-build.log)"
if tar --exclude=./build --exclude=./build-asan --exclude=./.git \
	--exclude='./node_modules' --exclude='./tests/*/node_modules' \
	--exclude='./crashpulse.db*' -c . |
	docker build --network host --build-arg BASE="$BASE_IMAGE" -f docker/Dockerfile \
		-t "$IMAGE" - >/tmp/crashpulse-docker-build.log 2>&1; then
	check "image builds" true
else
	tail -n 30 /tmp/crashpulse-docker-build.log
	check "image builds" false
	finish
fi

port=$(python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
url=http://127.0.0.1:$port
run() {
	docker run -d --name "$NAME" --network host -e CRASHPULSE_PORT="$port" \
		-v "$VOLUME:/var/lib/crashpulse" "$IMAGE" --listen "127.0.0.1:$port" \
		--db /var/lib/crashpulse/crashpulse.db --web /usr/local/share/crashpulse/web >/dev/null
}
check "container starts" run
up=0
for _ in $(seq 60); do
	curl -fsS "$url/healthz" >/dev/null 2>&1 && { up=1; break; }
	sleep 0.5
done
check "GET /healthz answers" [ "$up" = 1 ]
health=""
for _ in $(seq 40); do
	health=$(docker inspect -f '{{.State.Health.Status}}' "$NAME" 2>/dev/null)
	[ "$health" = healthy ] && break
	sleep 0.5
done
check "HEALTHCHECK reports healthy ($health)" [ "$health" = healthy ]
check "runs as a non-root user" [ "$(docker exec "$NAME" id -u)" != 0 ]
body='{"model":"eidv","speed_kmh":56}'
r1=$(curl -s "$url/api/v1/simulations" -H 'Content-Type: application/json' -d "$body")
check "POST a scenario -> result with metrics" grep -q '"cached":false.*"hic15"' <<<"$r1"
r2=$(curl -s "$url/api/v1/simulations" -H 'Content-Type: application/json' -d "$body")
check "the same POST -> cached" grep -q '"cached":true' <<<"$r2"
check "GET / serves the web page" bash -c "curl -fsS '$url/' | grep -qi '<html'"
check "SIGTERM stops the container cleanly" bash -c \
	"docker stop -t 20 '$NAME' >/dev/null && [ \"\$(docker inspect -f '{{.State.ExitCode}}' '$NAME')\" = 0 ]"
docker rm "$NAME" >/dev/null
run
for _ in $(seq 60); do curl -fsS "$url/healthz" >/dev/null 2>&1 && break; sleep 0.5; done
r3=$(curl -s "$url/api/v1/simulations" -H 'Content-Type: application/json' -d "$body")
check "the database volume survives a new container" grep -q '"cached":true' <<<"$r3"
docker logs "$NAME" 2>&1 | tail -n 3
finish
