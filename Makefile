# crashpulse - build, test, run.  Plain GNU make; objects under build/.
#   make run    install missing packages, build, start the daemon on 127.0.0.1:8080
#               (make run PORT=8091 DB=/tmp/try.db: another port and database)
#   make test   install missing packages, build, run every test
#   make check  the quick tier: the C unit tests, the CLI suites and the layers
#   make bench  benchmarks (figures and ratios against peers; never fail)
#   make asan   the test suite under AddressSanitizer + UBSan

CC      ?= cc
BUILD   ?= build
PKGS    := jansson sqlite3 libmicrohttpd nlopt nettle zlib
CFLAGS  ?= -O2 -g
override CFLAGS += -std=c11 -D_GNU_SOURCE -Wall -Wextra -Wpedantic -MMD -MP -pthread
CPPFLAGS += $(shell pkg-config --cflags $(PKGS) 2>/dev/null)
LDLIBS  += -lsundials_cvode -lsundials_nvecserial -lsundials_sunlinsoldense -lsundials_sunmatrixdense \
	   $(shell pkg-config --libs $(PKGS) 2>/dev/null) -lm

# Debian packages the build, the tests and the benchmarks need.
DEB_BUILD := build-essential pkg-config libsundials-dev libjansson-dev \
	     libsqlite3-dev sqlite3 libmicrohttpd-dev libnlopt-dev nettle-dev zlib1g-dev curl
DEB_TEST  := nodejs chromium python3 python3-scipy python3-numpy python3-venv slurm-wlm munge octave
DEB_BENCH := wrk python3-deap python3-numba

LIB_SRC  := $(wildcard common/*.c models/*.c study/*.c report/*.c api/*.c optim/*.c db/*.c signal/*.c)
CLI_SRC  := $(wildcard cli/*.c)
SRV_SRC  := $(wildcard server/*.c)
TEST_SRC := $(wildcard tests/test_*.c)
BENCH_SRC := $(wildcard bench/*.c)

LIB_OBJ  := $(LIB_SRC:%.c=$(BUILD)/%.o)
CLI_OBJ  := $(CLI_SRC:%.c=$(BUILD)/%.o)
SRV_OBJ  := $(SRV_SRC:%.c=$(BUILD)/%.o)
TEST_BIN := $(TEST_SRC:tests/%.c=$(BUILD)/tests/%)
BENCH_BIN := $(BENCH_SRC:bench/%.c=$(BUILD)/bench/%)
# fuzz targets: tests/fuzz/fuzz_NAME.c, corpus tests/fuzz/corpus_NAME/
FUZZ_TARGETS ?= scenario optimization sweep calibration vehicle route isomme tar zip gzip
FUZZ_ALL     := scenario optimization sweep calibration vehicle route isomme tar zip gzip
FUZZ_DRIVERS := $(FUZZ_ALL:%=$(BUILD)/tests/fuzz_%_driver)
FUZZ_SECONDS ?= 60
FUZZ_RUNS    ?= -1
DEB_FUZZ     := clang libclang-rt-14-dev
LIBA     := $(BUILD)/libcrashpulse.a
# the daemon's routes, access rules and job workers (server/ but main.c),
# linked into crashpulsed and the route fuzz target
SRVLIB   := $(BUILD)/libcrashpulsed.a
SRVLIB_OBJ := $(filter-out $(BUILD)/server/main.o,$(SRV_OBJ))
GEN_OBJ  := $(BUILD)/gen/kamal_json.o

.PHONY: all deps deps-test deps-bench build run test check bench asan clean install lint

all: build

# Install only what is missing (root: apt-get; else through sudo).
define apt_install
	@missing=""; for p in $(1); do \
		dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q "ok installed" || missing="$$missing $$p"; \
	done; \
	if [ -n "$$missing" ]; then \
		echo "deps: installing$$missing"; \
		SUDO=""; [ "$$(id -u)" = 0 ] || SUDO=sudo; \
		$$SUDO apt-get update -qq && \
		DEBIAN_FRONTEND=noninteractive $$SUDO apt-get install -y -qq --no-install-recommends $$missing; \
	fi
endef

deps:
	$(call apt_install,$(DEB_BUILD))

# Node.js and npm may come from elsewhere (NodeSource's nodejs bundles npm
# and conflicts with Debian's npm package): install only what is missing.
deps-test: deps
	$(call apt_install,$(DEB_TEST))
	@command -v node >/dev/null 2>&1 || $(MAKE) --no-print-directory deps-node
	@command -v npm >/dev/null 2>&1 || $(MAKE) --no-print-directory deps-npm

deps-bench: deps
	$(call apt_install,$(DEB_BENCH) $(DEB_TEST))

build: deps
	@$(MAKE) --no-print-directory binaries web-assets

binaries: $(BUILD)/crashpulse $(if $(SRV_SRC),$(BUILD)/crashpulsed) $(TEST_BIN) $(BENCH_BIN) \
	  $(FUZZ_DRIVERS)

$(LIBA): $(LIB_OBJ) $(GEN_OBJ)
	@mkdir -p $(@D)
	rm -f $@ && $(AR) rcs $@ $^

# kamal: the default vehicle file compiled into the library as the
# NUL-terminated kamal_default_json[] (api/kamal_data.c), so no binary
# depends on the working directory.  od is in coreutils.
$(BUILD)/gen/kamal_json.c: models/data/kamal.json
	@mkdir -p $(@D)
	{ echo 'const char kamal_default_json[] = {'; \
	  od -An -v -tx1 $< | sed -E 's/ ([0-9a-f]{2})/0x\1,/g'; echo '0};'; } >$@

$(GEN_OBJ): $(BUILD)/gen/kamal_json.c
	$(CC) $(CPPFLAGS) $(CFLAGS) -c $< -o $@

$(BUILD)/%.o: %.c
	@mkdir -p $(@D)
	$(CC) $(CPPFLAGS) $(CFLAGS) -c $< -o $@

$(BUILD)/crashpulse: $(CLI_OBJ) $(LIBA)
	$(CC) $(CFLAGS) $(LDFLAGS) $^ $(LDLIBS) -o $@

$(SRVLIB): $(SRVLIB_OBJ)
	@mkdir -p $(@D)
	rm -f $@ && $(AR) rcs $@ $^

$(BUILD)/crashpulsed: $(BUILD)/server/main.o $(SRVLIB) $(LIBA)
	$(CC) $(CFLAGS) $(LDFLAGS) $^ $(LDLIBS) -o $@

$(BUILD)/tests/%: $(BUILD)/tests/%.o $(LIBA)
	$(CC) $(CFLAGS) $(LDFLAGS) $^ $(LDLIBS) -o $@

# Fuzz targets (tests/fuzz/fuzz_NAME.c, corpus tests/fuzz/corpus_NAME/):
# each linked with a corpus-replay driver (make test: tests/fuzz/run_*.sh)
# or with libFuzzer (make fuzz, clang; FUZZ_TARGETS, FUZZ_SECONDS per target,
# FUZZ_RUNS to stop after so many executions; a crash is left in
# build-fuzz/crash-NAME-*); the lists are at
# the top, beside the other programs.

$(BUILD)/tests/fuzz_%_driver: $(BUILD)/tests/fuzz/fuzz_%.o $(BUILD)/tests/fuzz/driver.o $(LIBA)
	$(CC) $(CFLAGS) $(LDFLAGS) $^ $(LDLIBS) -o $@

$(BUILD)/tests/fuzz_route_driver: $(BUILD)/tests/fuzz/fuzz_route.o $(BUILD)/tests/fuzz/driver.o \
		$(SRVLIB) $(LIBA)
	$(CC) $(CFLAGS) $(LDFLAGS) $^ $(LDLIBS) -o $@

.PHONY: fuzz fuzz-isomme deps-fuzz
deps-fuzz: deps
	$(call apt_install,$(DEB_FUZZ))

fuzz: deps-fuzz
	@$(MAKE) --no-print-directory BUILD=build-fuzz CC=clang \
		CFLAGS="-O1 -g -fsanitize=fuzzer-no-link,address,undefined" build-fuzz/libcrashpulse.a \
		build-fuzz/libcrashpulsed.a
	@bad=""; for t in $(FUZZ_TARGETS); do \
		clang -O1 -g -std=c11 -D_GNU_SOURCE -fsanitize=fuzzer,address,undefined $(CPPFLAGS) \
			tests/fuzz/fuzz_$$t.c $$([ $$t = route ] && echo build-fuzz/libcrashpulsed.a) \
			build-fuzz/libcrashpulse.a $(LDLIBS) -o build-fuzz/fuzz_$$t || exit 1; \
		mkdir -p build-fuzz/corpus_$$t && cp tests/fuzz/corpus_$$t/* build-fuzz/corpus_$$t/; \
		len=8192; case $$t in isomme|tar|zip|gzip) len=65536;; esac; \
		echo "== fuzz $$t: $(FUZZ_SECONDS) s"; \
		build-fuzz/fuzz_$$t -max_total_time=$(FUZZ_SECONDS) -runs=$(FUZZ_RUNS) -max_len=$$len -timeout=20 \
			-rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix=build-fuzz/crash-$$t- \
			build-fuzz/corpus_$$t >build-fuzz/fuzz_$$t.log 2>&1; rc=$$?; \
		grep -E "^(stat::number_of_executed_units|stat::peak_rss_mb|SUMMARY|Test unit written|#[0-9]+ *DONE)" \
			build-fuzz/fuzz_$$t.log; \
		[ $$rc -eq 0 ] || bad="$$bad $$t"; \
	done; \
	if [ -n "$$bad" ]; then echo "fuzz: crashes in:$$bad (see build-fuzz/crash-*)"; exit 1; fi

fuzz-isomme:
	@$(MAKE) --no-print-directory fuzz FUZZ_TARGETS=isomme

$(BUILD)/bench/%: $(BUILD)/bench/%.o $(LIBA)
	$(CC) $(CFLAGS) $(LDFLAGS) $^ $(LDLIBS) -o $@

# RUN_FLAGS: more crashpulsed flags, e.g. RUN_FLAGS="--token-file token"
# PORT, DB: where it listens (always 127.0.0.1) and its database file,
# e.g. make run PORT=8091 DB=/tmp/try.db
RUN_FLAGS ?=
PORT ?= 8080
DB ?= crashpulse.db
run: build
	@echo "crashpulsed: http://127.0.0.1:$(PORT)/  (database $(DB))"
	@echo "  to require a token on writes and job routes:"
	@echo "    head -c 24 /dev/urandom | base64 > token && make run RUN_FLAGS='--token-file token'"
	@echo "    curl -H \"Authorization: Bearer \$$(cat token)\" ..."
	./$(BUILD)/crashpulsed --listen 127.0.0.1:$(PORT) --db $(DB) $(RUN_FLAGS)

test: deps-test build
	@BUILD=$(BUILD) tests/run.sh

# the quick tier (no daemon, no browser, no cluster): every C unit test,
# the CLI suites and the layer rules
check: binaries
	@BUILD=$(BUILD) tests/run.sh $(BUILD)/tests/test_* tests/cli/run_*.sh tests/layers/run_layers.sh tests/docs/run_docs.sh

bench: deps-bench build
	@BUILD=$(BUILD) bench/run.sh

asan:
	@$(MAKE) --no-print-directory deps-test
	@$(MAKE) --no-print-directory BUILD=build-asan CC=gcc \
		CFLAGS="-O1 -g -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined" \
		binaries
	@BUILD=build-asan ASAN=1 tests/run.sh

install: build
	install -d $(DESTDIR)/usr/local/bin $(DESTDIR)/usr/local/share/crashpulse
	install -m 755 $(BUILD)/crashpulse $(BUILD)/crashpulsed $(DESTDIR)/usr/local/bin/
	rm -rf $(DESTDIR)/usr/local/share/crashpulse/web
	cp -r web $(DESTDIR)/usr/local/share/crashpulse/web

lint:
	clang-format --dry-run $(LIB_SRC) $(CLI_SRC) $(SRV_SRC) $(TEST_SRC)
	cppcheck --quiet --enable=warning,performance --std=c11 -I. $(LIB_SRC) $(CLI_SRC) $(SRV_SRC)

clean:
	rm -rf build build-asan build-fuzz

# Web front end: uPlot from the committed npm lockfile into web/vendor/
# (served by crashpulsed from its own origin; no CDN).  npm comes with
# NodeSource's nodejs but is a separate, conflicting Debian package, so it
# is installed only when missing.
WEB_VENDOR := web/vendor/uPlot.esm.js web/vendor/uPlot.min.css
.PHONY: web-assets deps-npm
web-assets: $(WEB_VENDOR)

$(WEB_VENDOR) &: package-lock.json
	@command -v npm >/dev/null 2>&1 || $(MAKE) --no-print-directory deps-npm
	@[ node_modules/.package-lock.json -nt package-lock.json ] || npm ci --no-audit --no-fund --loglevel=error
	@mkdir -p web/vendor
	cp node_modules/uplot/dist/uPlot.esm.js node_modules/uplot/dist/uPlot.min.css web/vendor/

.PHONY: deps-node
deps-node:
	$(call apt_install,nodejs)

deps-npm:
	$(call apt_install,npm)

-include $(shell find $(BUILD) -name '*.d' 2>/dev/null)

# Docker: build the image on a local debootstrap'd bookworm base, run the
# container on loopback and check /healthz and a POST (docker/test.sh;
# exit 3 when dockerd cannot start here).
.PHONY: docker-test
docker-test: web-assets
	@bash docker/test.sh
