# Wheely toolchain. `make demo` runs the main job on shipped defaults; `make test` runs every test.
# Both install missing Debian packages first (as root), so a fresh Debian 12 machine needs nothing else.

PREFIX ?= /usr/local
DESTDIR ?=
BUILD ?= build
JOBS ?= $(shell nproc 2>/dev/null || echo 2)
CMAKE_FLAGS ?=

# Debian packages the build and tests need (gnuplot-nox: plots; groff-base + man-db: man page lint).
DEB_PACKAGES = g++ cmake make pkg-config libode-dev libeigen3-dev liburdfdom-dev libtinyxml-dev liburdfdom-tools \
  libcli11-dev libmsgpack-cxx-dev libboost-dev libgtest-dev bats bats-assert bats-support \
  groff-base man-db gnuplot-nox jq python3
FUZZ_PACKAGES = clang libclang-rt-14-dev

.PHONY: all deps build test unit e2e demo install fuzz bench clean

all: build

deps:
	@missing=""; for p in $(DEB_PACKAGES); do \
	  dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q "install ok installed" || missing="$$missing $$p"; \
	done; \
	if [ -z "$$missing" ]; then echo "deps: all Debian packages present"; \
	elif [ "$$(id -u)" = 0 ]; then \
	  echo "deps: installing$$missing"; \
	  apt-get update -q && DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends $$missing; \
	else echo "deps: missing packages; run: sudo apt-get install -y$$missing"; exit 1; fi

$(BUILD)/CMakeCache.txt:
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release $(CMAKE_FLAGS)

build: deps $(BUILD)/CMakeCache.txt
	cmake --build $(BUILD) -j$(JOBS)

unit: build
	cd $(BUILD) && ctest --output-on-failure -j$(JOBS)

e2e: build
	PATH="$(CURDIR)/$(BUILD)/bin:$$PATH" bats tests/e2e

test: unit e2e

demo: build
	PATH="$(CURDIR)/$(BUILD)/bin:$$PATH" ./scripts/demo.sh

install: build
	DESTDIR="$(DESTDIR)" cmake --install $(BUILD) --prefix $(PREFIX)

# libFuzzer on the stream reader: clang with ASan and UBSan; FUZZ_SECONDS of fuzzing (default 600).
FUZZ_SECONDS ?= 600
fuzz:
	@for p in $(FUZZ_PACKAGES); do dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q "install ok installed" || \
	  { [ "$$(id -u)" = 0 ] && apt-get install -y -q $$p || { echo "fuzz: needs $$p"; exit 1; }; }; done
	mkdir -p build-fuzz
	clang++ -std=c++20 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined \
	  -DMSGPACK_DEFAULT_API_VERSION=3 -DMSGPACK_NO_BOOST -Ilib fuzz/stream_reader_fuzz.cpp lib/io/record.cpp lib/io/stream.cpp \
	  -o build-fuzz/stream_reader_fuzz
	./fuzz/run.sh build-fuzz/stream_reader_fuzz $(FUZZ_SECONDS)

# Benchmarks (need libmujoco-dev, python3-torch and libopenblas0-pthread; never part of the tests).
bench: build
	./bench/sim/run.sh $(BUILD)
	BUILD=$(BUILD) ./bench/nn/run.sh
	./bench/train/throughput.sh $(BUILD)

clean:
	rm -rf $(BUILD) build-fuzz
