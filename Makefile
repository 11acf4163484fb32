# Thin wrapper over scripts/install-deps and the CMake presets.
#   make demo   install what is missing, build, run the main job on data/
#   make test   install what is missing, build (warnings as errors), run every test
PRESET ?= ci
JOBS   ?= 2
BUILD  := build/$(PRESET)

.PHONY: deps build demo test asan bench clean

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

bench: deps
	@cmake --preset bench >/dev/null
	@cmake --build --preset bench -j $(JOBS)
	@bench/run build/bench

clean:
	rm -rf build
