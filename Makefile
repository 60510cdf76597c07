# ddmr: the two entry points are `make reproduce` and `make test`; both do all the set-up.
BUILD_DIR ?= build
BUILD_TYPE ?= Release
JOBS ?= $(shell nproc 2>/dev/null || echo 2)
OUT ?= results
DDMR := $(BUILD_DIR)/apps/ddmr/ddmr

# The sanitizer build (clang): the whole test suite under ASan + UBSan, and the fuzz targets, in
# one build folder, so that the layers are compiled once for both: every object also carries
# libFuzzer's coverage hooks (-fsanitize=fuzzer-no-link), which only count and compare in the
# tests (the ASan runtime provides them); only the fuzz targets link libFuzzer.
SAN_DIR ?= build-san
ASAN_DIR ?= $(SAN_DIR)
FUZZ_DIR ?= $(SAN_DIR)
SAN_BUILD_TYPE ?= RelWithDebInfo
FUZZ_TARGETS := scenario set table_csv sweep_file data_csv mission
FUZZ_TARGETS += path_csv  # missions: path files
# seconds per fuzz target: `make fuzz`, and the short run inside `make test`
FUZZ_SECONDS ?= 300
FUZZ_SMOKE_SECONDS ?= 20
SAN_ENV := ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
# Left out of the sanitizer run only: three numerical sweeps that took 295 s of its 526 s of test
# CPU (18 times their release time); the same terms and solvers run under the sanitizers at
# smaller sizes in the other PowerTrain and ExactPowerTrain tests, and these three run in the
# release suite.
SAN_SKIP := ^(PowerTrain\.BalanceClosesWhileTurning|PowerTrain\.BalanceClosesForEachTermAloneAndAllTogether|ExactPowerTrainSeeded\.RandomInputsAndPowerTrainsAgreeOrDecline)$$
# lld links the sanitizer build's ~90 executables 2.5 times faster than ld.bfd
SAN_CMAKE := -DCMAKE_BUILD_TYPE=$(SAN_BUILD_TYPE) -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
             -DCMAKE_EXE_LINKER_FLAGS=-fuse-ld=lld \
             -DDDMR_SANITIZE=ON -DDDMR_TOML_HEADER_ONLY=ON -DDDMR_BUILD_BENCH=OFF \
             -DDDMR_BUILD_PYTHON=OFF -DDDMR_BUILD_FUZZ=ON -DDDMR_BUILD_TESTS=ON

.PHONY: all deps configure build test test-release test-asan fuzz-build fuzz fuzz-smoke reproduce \
        bench clean

all: build

deps:
	@bash scripts/install-deps.sh

configure: deps
	@cmake -S . -B $(BUILD_DIR) -DCMAKE_BUILD_TYPE=$(BUILD_TYPE) >/dev/null

build: configure
	@cmake --build $(BUILD_DIR) -j $(JOBS)

# The release suite, the same suite under ASan + UBSan, then each fuzz target for a short time.
test: test-release test-asan fuzz-smoke

test-release: build
	@cd $(BUILD_DIR) && ctest --output-on-failure -j $(JOBS)

test-asan: deps
	@cmake -S . -B $(ASAN_DIR) $(SAN_CMAKE) >/dev/null
	@cmake --build $(ASAN_DIR) -j $(JOBS)
	@cd $(ASAN_DIR) && $(SAN_ENV) ctest --output-on-failure -j $(JOBS) -E '$(SAN_SKIP)'

fuzz-build: deps
	@cmake -S . -B $(FUZZ_DIR) $(SAN_CMAKE) >/dev/null
	@cmake --build $(FUZZ_DIR) -j $(JOBS) --target $(addprefix fuzz_,$(FUZZ_TARGETS))

fuzz: fuzz-build
	@bash scripts/run-fuzz.sh $(FUZZ_DIR) $(FUZZ_SECONDS) $(FUZZ_TARGETS)

fuzz-smoke: fuzz-build
	@bash scripts/run-fuzz.sh $(FUZZ_DIR) $(FUZZ_SMOKE_SECONDS) $(FUZZ_TARGETS)

reproduce: build
	@$(DDMR) reproduce --plot --out $(OUT)

bench: build
	@$(BUILD_DIR)/bench/ddmr_bench

clean:
	@rm -rf $(BUILD_DIR) $(ASAN_DIR) $(FUZZ_DIR) build-asan build-fuzz
