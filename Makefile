# Entry points for a fresh Debian 12 machine. Each target installs what is missing first.
BUILD_DIR := build
JOBS ?= 2
CMAKE ?= cmake

.PHONY: all deps configure build test demo bench clean

all: build

deps:
	@scripts/install-deps

$(BUILD_DIR)/build.ninja:
	$(CMAKE) --preset default

configure: deps $(BUILD_DIR)/build.ninja

build: configure
	$(CMAKE) --build $(BUILD_DIR) -j $(JOBS)

test: build
	ctest --test-dir $(BUILD_DIR) --output-on-failure -j $(JOBS)

demo: build
	scripts/demo $(BUILD_DIR)

bench: build
	@scripts/install-deps bench
	bench/run $(BUILD_DIR)

clean:
	rm -rf $(BUILD_DIR)
