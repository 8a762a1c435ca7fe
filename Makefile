# Entry points for a fresh Debian 12 machine. Each target installs what is missing first.
BUILD_DIR := build
JOBS ?= 2
CMAKE ?= cmake

.PHONY: all deps configure build test demo bench clean test-sanitize fuzz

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

# The whole C++ suite under AddressSanitizer + UndefinedBehaviorSanitizer (the Python module is left out:
# it would need the sanitizer runtime preloaded into the interpreter; the installed-package test and
# valgrind, which cannot run a sanitized binary, too; and the LASA end-to-end run, minutes at full speed,
# whose pieces the unit tests exercise under the sanitizers).
test-sanitize: deps
	$(CMAKE) --preset sanitize
	$(CMAKE) --build build-sanitize -j $(JOBS)
	ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1 \
	  ctest --test-dir build-sanitize --output-on-failure -j $(JOBS) -E 'consumer_package|python|_py$$|error_catalogue|valgrind|callgrind|cli_lasa'

# Every libFuzzer target for FUZZ_SECONDS each (default 60); corpus and crashes under fuzz/.
FUZZ_SECONDS ?= 60
FUZZ_RUNS ?=
fuzz: deps
	@scripts/install-deps fuzz
	$(CMAKE) --preset fuzz
	$(CMAKE) --build build-fuzz -j $(JOBS) --target fuzz_targets
	FUZZ_SECONDS=$(FUZZ_SECONDS) FUZZ_RUNS=$(FUZZ_RUNS) fuzz/run build-fuzz

clean:
	rm -rf $(BUILD_DIR) build-sanitize build-fuzz build-python
