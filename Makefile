# SPDX-License-Identifier: MIT
# Thin wrapper over scripts/install-deps and the CMake presets.
#   make demo   install what is missing, build, run the main job on data/
#   make test   install what is missing, build (warnings as errors), run every test
#   make asan   the same under AddressSanitizer + UndefinedBehaviorSanitizer
#   make fuzz   build the libFuzzer targets (clang) and run each for FUZZ_SECONDS (default 60)
PRESET ?= ci
JOBS   ?= 2
BUILD  := build/$(PRESET)

.PHONY: deps build demo test asan fuzz bench clean

deps:
	@scripts/install-deps

build: deps
	@cmake --preset $(PRESET) >/dev/null
	@cmake --build --preset $(PRESET) -j $(JOBS)

demo: build
	@scripts/demo $(BUILD)

test: build
	@ctest --preset $(PRESET) -j $(JOBS)

asan:
	@$(MAKE) --no-print-directory test PRESET=asan

fuzz: deps
	@fuzz/run $(or $(FUZZ_SECONDS),60)

bench: deps
	@cmake --preset bench >/dev/null
	@cmake --build --preset bench -j $(JOBS)
	@CLI_BENCH=$${CLI_BENCH:-1} bench/run build/bench

clean:
	rm -rf build
