# granshock: the two commands of the README are `make demo` and `make test`.
# Each installs missing Debian packages (scripts/install-deps.sh), configures and builds.
BUILD ?= build
JOBS ?= $(shell nproc)
# Warnings are errors for everyone, CI included.
CMAKE_FLAGS ?= -DGRANSHOCK_WERROR=ON

.PHONY: deps configure build develop install paper paper-quick demo test test-sanitize test-clang format format-check tidy bench clean

deps:
	@bash scripts/install-deps.sh

configure: deps
	@cmake -S . -B $(BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Release $(CMAKE_FLAGS) > $(BUILD).configure.log 2>&1 || (cat $(BUILD).configure.log; exit 1)

build: configure
	@cmake --build $(BUILD) -j $(JOBS)
	@bash scripts/install-python-path.sh

# `make develop`: `import granshock` gives this checkout's python/ (granshock.pth in Debian's
# site directory), even where another checkout's build had it (a plain `make` keeps that one)
develop: build
	@bash scripts/install-python-path.sh --claim

# `make install PREFIX=/usr/local`: the executable, configs, Python package and docs (cmake --install)
PREFIX ?= /usr/local
install: build
	cmake --install $(BUILD) --prefix $(PREFIX)

# The main job: the paper end to end (MD series, continuum, analysis, figures, report, regime
# map), about 5 minutes on 2 cores; `make paper-quick` is the under-1-minute first look.
paper: build
	./$(BUILD)/granshock paper --out out/paper
	@echo "report: out/paper/report.html (and report.md, report.json)"

paper-quick: build
	./$(BUILD)/granshock paper --quick --out out/paper-quick
	@echo "report: out/paper-quick/report.html (and report.md, report.json)"

# The engine's validation run (elastic hard spheres, equation of state): builds only the
# executable it runs (the tests, benchmarks and Python module are `make build`'s).
demo: configure
	@cmake --build $(BUILD) -j $(JOBS) --target granshock
	./$(BUILD)/granshock md configs/box.toml --force --out out/box
	@/usr/bin/python3 python/granshock/report_box.py out/box

test: build
	@bash scripts/check-format.sh
	@/usr/bin/python3 scripts/check-function-length.py .
	@/usr/bin/python3 scripts/check-includes.py .
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS)
	@$(MAKE) --no-print-directory test-sanitize
	@$(MAKE) --no-print-directory test-clang

# The engine's tests (md_tests) built with AddressSanitizer + UndefinedBehaviorSanitizer in
# build-asan/; any report fails (about 3 minutes on 2 cores)
test-sanitize: deps
	@cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=Release -DGRANSHOCK_SANITIZE=ON $(CMAKE_FLAGS) > build-asan.configure.log 2>&1 || (cat build-asan.configure.log; exit 1)
	@cmake --build build-asan -j $(JOBS) --target md_tests
	ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1 ./build-asan/tests/md_tests

# The same tests built by the second compiler, clang, warnings as errors, in build-clang/ (about a minute)
test-clang: deps
	@CC=clang CXX=clang++ cmake -S . -B build-clang -G Ninja -DCMAKE_BUILD_TYPE=Release $(CMAKE_FLAGS) > build-clang.configure.log 2>&1 || (cat build-clang.configure.log; exit 1)
	@cmake --build build-clang -j $(JOBS) --target md_tests
	./build-clang/tests/md_tests

# Style: .clang-format (checked by `make test`: scripts/check-format.sh) and .clang-tidy
format: deps
	git ls-files '*.cpp' '*.hpp' '*.h' '*.cc' | xargs clang-format -i

format-check: deps
	@bash scripts/check-format.sh

# clang-tidy with .clang-tidy's checks over src/ and apps/ (about 10 minutes on 2 cores; not in CI)
tidy: configure
	run-clang-tidy -p $(BUILD) -j $(JOBS) -quiet 'src/|apps/'

bench: build
	./$(BUILD)/bench/md_throughput --benchmark_repetitions=5 --benchmark_report_aggregates_only=true

clean:
	rm -rf $(BUILD) $(BUILD).configure.log build-asan build-asan.configure.log build-clang build-clang.configure.log out
