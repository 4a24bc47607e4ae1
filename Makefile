# sublens: top-level Makefile.
# Builds lib/ into build/libsublens.a, every tools/<name>/main.cpp into bin/<name>,
# the GoogleTest suite into bin/unit-tests and bench/*.cpp into bin/bench-*.
# The experiment DAG lives in experiments/*.mk and is included below.

SHELL := bash
.SHELLFLAGS := -eu -o pipefail -c
.DELETE_ON_ERROR:
.SUFFIXES:
MAKEFLAGS += --no-builtin-rules

PYTHON ?= /usr/bin/python3
# Prefix for every tool call of the experiment DAG, e.g. LAUNCH='srun -n1 -c4'.
LAUNCH ?=
# The machine CI and developers share is one kind, so tune for it; override for portable builds.
ARCH_FLAGS ?= -march=native
WERROR ?= $(if $(CI),-Werror,)

CXX ?= g++
# GCC 12 reports its own AVX-512 intrinsics (_mm512_undefined_pd in avx512fintrin.h, inlined
# through Eigen) as maybe-uninitialized: GCC bug 105593, fixed in GCC 13. Not our code.
GCC_BUG_FLAGS := -Wno-maybe-uninitialized
PKGS := eigen3 cfitsio libcerf libcrypto nlopt
CXXFLAGS := -std=c++20 -O2 -g1 $(ARCH_FLAGS) -Wall -Wextra $(GCC_BUG_FLAGS) $(WERROR) -pthread -MMD -MP \
            -Ilib -Itests/unit -Ibuild/generated $(patsubst -I%,-isystem %,$(shell pkg-config --cflags $(PKGS) 2>/dev/null)) \
            -isystem /usr/include/suitesparse 
LDLIBS := $(shell pkg-config --libs $(PKGS) 2>/dev/null) -lcholmod -lgmp -lmpfr -pthread
GTEST_LIBS := -lgtest -lgmock -lgtest_main

LIB_SRC := $(sort $(wildcard lib/*/*.cpp))
LIB_OBJ := $(LIB_SRC:%.cpp=build/obj/%.o)
TOOLS := $(sort $(notdir $(patsubst %/,%,$(dir $(wildcard tools/*/main.cpp)))))
TOOL_BINS := $(TOOLS:%=bin/%)
TEST_SRC := $(sort $(wildcard tests/unit/*/*.cpp))
TEST_OBJ := $(TEST_SRC:%.cpp=build/obj/%.o)
BENCH_SRC := $(sort $(wildcard bench/*.cpp))
BENCH_BINS := $(BENCH_SRC:bench/%.cpp=bin/bench-%)

.PHONY: all build tools deps test unit-test e2e-test bench clean quick reproduce help
.DEFAULT_GOAL := all

# `make`: install missing packages, build the tools (not the tests and benchmarks: the quick
# run needs only bin/<tool>, and their third of the compile time), run the quick reproduction.
all: deps
	$(MAKE) -j2 tools
	$(MAKE) quick

help:
	@echo "make            deps + tools + quick reproduction (see README)"
	@echo "make build      build every tool, the unit tests and the benchmarks into bin/"
	@echo "make tools      build the tools alone"
	@echo "make test       deps + build + unit and end-to-end tests"
	@echo "make bench      benchmarks, figures printed as JSON"
	@echo "make reproduce  every experiment of He et al. 2022 (PROFILE=full; report in paper/report.md)"
	@echo "make quick      the reduced reproduction (PROFILE=quick, the default of plain make)"
	@echo "make p1 | p2    one projection's fits of PROFILE (default quick)"
	@echo "make report | timings | claims | figures   the parts of PROFILE's run"
	@echo "make paper-figures   the paper's multi-panel figures (Figs 5-8, 10-13, A1-A4) of PROFILE's run"
	@echo "make report-again    the claims, timings and report again from PROFILE's results alone (runs nothing else)"
	@echo "LAUNCH='srun -n1 -c4'  runs every DAG step on a Slurm node; THREADS=4 gives each tool 4 threads"
	@echo "PARTICLES=mine.fits RESULTS=DIR  the DAG on your own galaxy's particles (README: Your own galaxy)"

deps:
	@scripts/deps.sh deps.txt

build: $(TOOL_BINS) bin/unit-tests $(BENCH_BINS)
tools: $(TOOL_BINS)

# The git commit is baked into lib/core/version.cpp; the header is rewritten only when it changes.
# "-dirty" means the code differs from the commit: changes under results/ (the DAG's outputs,
# rewritten by every run) do not count, so a running DAG never relinks the tools under itself.
GIT_COMMIT := $(shell c=$$(git rev-parse --short=12 HEAD 2>/dev/null) || { echo unknown; exit; }; \
  if git diff --quiet HEAD -- . ':(exclude)results' 2>/dev/null; then echo $$c; else echo $$c-dirty; fi)
build/generated/git_commit.hpp: FORCE
	@mkdir -p $(@D)
	@t=$@.new.$$$$; echo '#pragma once' > $$t; echo '#define SUBLENS_GIT_COMMIT "$(GIT_COMMIT)"' >> $$t; \
	  if cmp -s $$t $@; then rm -f $$t; else mv -f $$t $@; fi
.PHONY: FORCE
FORCE:

build/obj/lib/core/version.o: build/generated/git_commit.hpp

build/obj/%.o: %.cpp
	@mkdir -p $(@D)
	$(CXX) $(CXXFLAGS) -c $< -o $@

build/libsublens.a: $(LIB_OBJ)
	@mkdir -p $(@D)
	rm -f $@
	ar rcs $@ $^

bin/%: build/obj/tools/%/main.o build/libsublens.a
	@mkdir -p $(@D)
	$(CXX) $(CXXFLAGS) $< build/libsublens.a $(LDLIBS) -o $@

bin/unit-tests: $(TEST_OBJ) build/libsublens.a
	@mkdir -p $(@D)
	$(CXX) $(CXXFLAGS) $(TEST_OBJ) build/libsublens.a $(GTEST_LIBS) $(LDLIBS) -o $@

bin/bench-%: build/obj/bench/%.o build/libsublens.a
	@mkdir -p $(@D)
	$(CXX) $(CXXFLAGS) $< build/libsublens.a $(LDLIBS) -o $@

# `make test`: what CI runs. Prints one closing line "N passed, N failed".
test: deps
	$(MAKE) -j2 build
	scripts/run-tests.sh

unit-test: bin/unit-tests
	bin/unit-tests

e2e-test: $(TOOL_BINS)
	scripts/run-tests.sh --e2e-only

bench: build
	scripts/run-bench.sh

clean:
	rm -rf build bin

-include $(LIB_OBJ:.o=.d) $(TEST_OBJ:.o=.d) $(BENCH_SRC:%.cpp=build/obj/%.d) \
         $(TOOLS:%=build/obj/tools/%/main.d)

# The experiment DAG (quick, reproduce, per-projection and single targets): experiments/reproduce.mk.
-include $(sort $(wildcard experiments/*.mk))
