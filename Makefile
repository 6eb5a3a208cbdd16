# cplace: the README's commands. `make demo` and `make test` install whatever is missing
# (Debian packages, a .venv with the package), build, and run; both are idempotent and fast when
# nothing changed.

PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
export PATH := $(CURDIR)/$(BIN):$(PATH)
# ccache keys on paths relative to the checkout, so a fresh clone (CI) reuses the cache.
export CCACHE_BASEDIR := $(CURDIR)

CMAKE := $(BIN)/cmake
CMAKE_FLAGS := -G Ninja -DCMAKE_BUILD_TYPE=Release
RELEASE_DIR := build/release
ASAN_DIR := build/asan
STAMPS := .make

CORE_SOURCES := CMakeLists.txt pyproject.toml $(shell find cpp bindings cmake -type f 2>/dev/null)
CPP_FORMATTED := $(shell find cpp bindings tests/cpp benchmarks examples -name '*.h' -o -name '*.cpp' 2>/dev/null)

.PHONY: all demo test docs system-deps venv install cpp-build cpp-test asan-test pytest lint \
        format-check format stubs bench clean

all: install cpp-build

demo: install
	$(BIN)/cplace demo

# Runs every suite even when one fails; exits non-zero if any did.
test: install cpp-build
	@failed=""; \
	$(MAKE) --no-print-directory format-check || failed="$$failed format-check"; \
	$(MAKE) --no-print-directory lint         || failed="$$failed lint"; \
	$(MAKE) --no-print-directory cpp-test     || failed="$$failed ctest"; \
	$(MAKE) --no-print-directory asan-test    || failed="$$failed asan-ctest"; \
	$(MAKE) --no-print-directory pytest       || failed="$$failed pytest"; \
	if [ -n "$$failed" ]; then echo "make test: FAILED:$$failed"; exit 1; fi; \
	echo "make test: all suites passed"

system-deps:
	@PYTHON=$(PYTHON) bash tools/install-system-deps.sh

$(STAMPS):
	@mkdir -p $@

# The virtual environment with the build requirements (read from pyproject.toml), cmake and ninja.
$(STAMPS)/venv: pyproject.toml | $(STAMPS)
	@$(MAKE) --no-print-directory system-deps
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip
	$(BIN)/python tools/build_requirements.py > $(STAMPS)/build-requirements.txt
	$(BIN)/python -m pip install -q -r $(STAMPS)/build-requirements.txt
	@touch $@

# The package, installed editable: Python sources are used in place, the extension is rebuilt
# (incrementally, in build/<wheel tag>) when the C++ sources change.
$(STAMPS)/install: $(STAMPS)/venv $(CORE_SOURCES)
	@$(MAKE) --no-print-directory system-deps
	$(BIN)/python -m pip install -q --no-build-isolation -e '.[test,dev]'
	@touch $@

venv: $(STAMPS)/venv
install: system-deps $(STAMPS)/install

cpp-build: $(STAMPS)/venv
	@test -f $(RELEASE_DIR)/CMakeCache.txt || $(CMAKE) -S . -B $(RELEASE_DIR) $(CMAKE_FLAGS) -DBUILD_TESTING=ON
	$(CMAKE) --build $(RELEASE_DIR)

cpp-test: cpp-build
	$(BIN)/ctest --test-dir $(RELEASE_DIR) --output-on-failure

asan-test: $(STAMPS)/venv
	@test -f $(ASAN_DIR)/CMakeCache.txt || $(CMAKE) -S . -B $(ASAN_DIR) -G Ninja \
	  -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCPLACE_SANITIZE=ON -DBUILD_TESTING=ON
	$(CMAKE) --build $(ASAN_DIR)
	ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1 \
	  $(BIN)/ctest --test-dir $(ASAN_DIR) --output-on-failure

pytest: install
	$(BIN)/python -m pytest

lint: $(STAMPS)/venv
	$(BIN)/ruff check python tests benchmarks examples

format-check:
	clang-format --dry-run --Werror $(CPP_FORMATTED)

format:
	clang-format -i $(CPP_FORMATTED)
	$(BIN)/ruff format python tests benchmarks examples

# The API reference: C++ (Doxygen, from the public headers) into build/docs/cpp/html, Python
# (pdoc, from the package's docstrings and _core's signatures) into build/docs/python; warnings
# fail either (tests/python/test_docs.py builds both and checks their indexes).
docs: install
	doxygen docs/Doxyfile
	$(BIN)/python tools/build_python_docs.py build/docs/python
	@echo "docs: build/docs/cpp/html/index.html, build/docs/python/cplace.html"

# The typing stub of the compiled module, generated from it (tests/python/test_package.py checks
# that the committed one is current).
stubs: install
	$(BIN)/python tools/generate_stubs.py python/cplace/_core.pyi

bench: install cpp-build
	$(CMAKE) -S . -B $(RELEASE_DIR) -DCPLACE_BUILD_BENCHMARKS=ON
	$(CMAKE) --build $(RELEASE_DIR)
	@for b in benchmarks/*.py; do echo "== $$b"; $(BIN)/python $$b || exit 1; done

clean:
	rm -rf build $(STAMPS)
