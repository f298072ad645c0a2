# Wheely toolchain. `make demo` runs the main job on shipped defaults; `make test` runs every test.
# Both install missing Debian packages first (as root), so a fresh Debian 12 machine needs nothing else.

PREFIX ?= /usr/local
DESTDIR ?=
BUILD ?= build
JOBS ?= $(shell nproc 2>/dev/null || echo 2)
CMAKE_FLAGS ?=

# Debian packages the build and tests need (gnuplot-nox: plots; groff-base + man-db: man page lint; libjs-three:
# the three.js that metrics replay inlines into its pages).
DEB_PACKAGES = g++ cmake make pkg-config libode-dev libeigen3-dev liburdfdom-dev libtinyxml-dev liburdfdom-tools \
  libcli11-dev libmsgpack-cxx-dev libboost-dev zlib1g-dev libgtest-dev bats bats-assert bats-support \
  groff-base man-db gnuplot-nox jq python3 libopenmpi-dev openmpi-bin libjs-three
# Only the end-to-end tests need these (chromium: loads a replay page headless; python3-msgpack:
# tests/e2e/demo.bats reads the demo's streams without going through metrics; python3-onnx, python3-opencv and
# python3-numpy: tests/e2e/export.bats checks the exported ONNX files with onnx's checker and runs them with
# OpenCV's ONNX importer, an evaluator of its own; parallel: GNU parallel, which bats --jobs runs the files with);
# make test installs them too.
DEB_PACKAGES_TEST = chromium python3-msgpack python3-onnx python3-opencv python3-numpy parallel
FUZZ_PACKAGES = clang libclang-rt-14-dev

.PHONY: all deps test-deps build compile test unit e2e demo install uninstall fuzz bench clean

all: build

# $(call install_missing,TARGET,PACKAGES): installs the missing ones as root, else names them and fails.
define install_missing
	@missing=""; for p in $(2); do \
	  dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q "install ok installed" || missing="$$missing $$p"; \
	done; \
	if [ -z "$$missing" ]; then echo "$(1): all Debian packages present"; \
	elif [ "$$(id -u)" = 0 ]; then \
	  echo "$(1): installing$$missing"; \
	  apt-get update -q && DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends $$missing; \
	else echo "$(1): missing packages; run: sudo apt-get install -y$$missing"; exit 1; fi
endef

deps:
	$(call install_missing,deps,$(DEB_PACKAGES))

test-deps: deps
	$(call install_missing,test-deps,$(DEB_PACKAGES_TEST))

$(BUILD)/CMakeCache.txt:
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release $(CMAKE_FLAGS)

build: deps
	@$(MAKE) --no-print-directory compile

# The build alone, without the package check: what install needs (it never runs apt-get).
compile: $(BUILD)/CMakeCache.txt
	cmake --build $(BUILD) -j$(JOBS)

unit: build
	cd $(BUILD) && ctest --output-on-failure -j$(JOBS)

# The bats files JOBS at a time, each file's tests in order (a file's tests share its setup_file fixtures); many
# tests wait on a pipe, a FIFO's peer or Chromium more than they compute. The longest file (ppo-train.bats: the
# smoke run's training) goes first, so that the other files fill the other jobs meanwhile instead of after it.
# e2e builds first, so install.bats's make install finds the build current and relinks nothing under the others.
E2E_FIRST = tests/e2e/ppo-train.bats
e2e: build test-deps
	PATH="$(CURDIR)/$(BUILD)/bin:$$PATH" bats --jobs $(JOBS) --no-parallelize-within-files \
	  $(E2E_FIRST) $(filter-out $(E2E_FIRST),$(sort $(wildcard tests/e2e/*.bats)))

test: unit e2e

demo: build
	PATH="$(CURDIR)/$(BUILD)/bin:$$PATH" ./scripts/demo.sh

# Programs, man pages, share/wheely (terrains, configs, policies, robots) and share/doc/wheely (README, LICENSE,
# docs). Builds if needed but installs no packages: a missing one stops CMake with its name.
install: compile
	DESTDIR="$(DESTDIR)" cmake --install $(BUILD) --prefix $(PREFIX)

# Removes what the last install from $(BUILD) wrote (its install_manifest.txt lists the paths under PREFIX; give
# the same DESTDIR), then the directories it made that are left empty.
uninstall:
	@test -f $(BUILD)/install_manifest.txt || { echo "uninstall: $(BUILD)/install_manifest.txt not found: nothing installed from $(BUILD)"; exit 1; }
	@while IFS= read -r f || [ -n "$$f" ]; do rm -f "$(DESTDIR)$$f"; done < $(BUILD)/install_manifest.txt
	@for d in "$(DESTDIR)$(PREFIX)/share/wheely" "$(DESTDIR)$(PREFIX)/share/doc/wheely"; do \
	  [ -d "$$d" ] && find "$$d" -depth -type d -empty -delete; true; done
	@echo "uninstall: removed the $$(grep -c "" $(BUILD)/install_manifest.txt) files $(BUILD)/install_manifest.txt lists"

# libFuzzer on the three readers of outside input (streams, URDFs, action streams): clang with ASan and UBSan;
# FUZZ_SECONDS of fuzzing each (default 600), FUZZ_TARGETS to pick some; the URDF loader with its dictionary of
# URDF elements, nesting and huge values (fuzz/urdf_loader.dict).
FUZZ_SECONDS ?= 600
FUZZ_TARGETS ?= stream_reader urdf_loader action_reader
FUZZ_FLAGS = -std=c++20 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined \
  -DMSGPACK_DEFAULT_API_VERSION=3 -DMSGPACK_NO_BOOST -Ilib
# The stream and action readers need lib/io alone.
FUZZ_IO = $(wildcard lib/io/*.cpp)
# The URDF loader and what it builds: the model, its STL meshes.
FUZZ_ROBOT = lib/robot/model.cpp lib/robot/stl.cpp lib/robot/urdf.cpp
fuzz:
	@for p in $(FUZZ_PACKAGES); do dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q "install ok installed" || \
	  { [ "$$(id -u)" = 0 ] && apt-get install -y -q $$p || { echo "fuzz: needs $$p"; exit 1; }; }; done
	mkdir -p build-fuzz
	clang++ $(FUZZ_FLAGS) fuzz/stream_reader_fuzz.cpp $(FUZZ_IO) -o build-fuzz/stream_reader_fuzz
	clang++ $(FUZZ_FLAGS) $$(pkg-config --cflags urdfdom tinyxml eigen3) fuzz/urdf_loader_fuzz.cpp $(FUZZ_ROBOT) \
	  $$(pkg-config --libs urdfdom tinyxml) -o build-fuzz/urdf_loader_fuzz
	clang++ $(FUZZ_FLAGS) fuzz/action_reader_fuzz.cpp $(FUZZ_IO) -o build-fuzz/action_reader_fuzz
	for t in $(FUZZ_TARGETS); do \
	  d=; case $$t in stream_reader) c=fuzz/corpus;; urdf_loader) c=fuzz/corpus/urdf d=fuzz/urdf_loader.dict;; \
	  action_reader) c=fuzz/corpus/actions;; esac; \
	  ./fuzz/run.sh build-fuzz/$${t}_fuzz $(FUZZ_SECONDS) $$c $$d || exit 1; done

# Benchmarks (need libmujoco-dev, python3-torch and libopenblas0-pthread). Their programs are CMake targets
# (WHEELY_BENCH, on by default), so every build, and so `make test`, compiles and links them; only this runs them.
bench: build
	./bench/sim/run.sh $(BUILD)
	BUILD=$(BUILD) ./bench/nn/run.sh
	BUILD=$(BUILD) ./bench/nn/controllers.sh
	BUILD=$(BUILD) ./bench/nn/controller-pipe.sh
	./bench/train/throughput.sh $(BUILD)

clean:
	rm -rf $(BUILD) build-fuzz
