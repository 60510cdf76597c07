# ddmr: the two entry points are `make reproduce` and `make test`; both do all the set-up.
BUILD_DIR ?= build
BUILD_TYPE ?= Release
JOBS ?= $(shell nproc 2>/dev/null || echo 2)
OUT ?= results
DDMR := $(BUILD_DIR)/apps/ddmr/ddmr

.PHONY: all deps configure build test reproduce bench clean

all: build

deps:
	@bash scripts/install-deps.sh

configure: deps
	@cmake -S . -B $(BUILD_DIR) -DCMAKE_BUILD_TYPE=$(BUILD_TYPE) >/dev/null

build: configure
	@cmake --build $(BUILD_DIR) -j $(JOBS)

test: build
	@cd $(BUILD_DIR) && ctest --output-on-failure -j $(JOBS)

reproduce: build
	@$(DDMR) reproduce --plot --out $(OUT)

bench: build
	@$(BUILD_DIR)/bench/ddmr_bench

clean:
	@rm -rf $(BUILD_DIR)
