# Two commands on a fresh machine: `make demo` and `make test`. Each creates .venv/
# and installs what it needs, once (the stamp is keyed to pyproject.toml).
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

.PHONY: demo test fuzz bench bench-smoke codes examples clean system-tools-demo system-tools-test system-tools-bench

GLTF_VALIDATOR := gltf-validator@2.0.0-dev.3.10
# three.js for `sketch2scene view`, vendored here and served from disk (nothing is
# fetched when the viewer runs).
THREE := three@0.187.0

# Long silent steps (pip unpacking torch, npm) run under .ci/heartbeat, which prints a
# line whenever the step has been quiet for two seconds.
HEARTBEAT := $(PYTHON) .ci/heartbeat

$(STAMP): pyproject.toml Makefile | system-tools-demo
	test -x $(PY) || $(HEARTBEAT) "creating $(VENV)" -- $(PYTHON) -m venv $(VENV)
	$(HEARTBEAT) "upgrading pip" -- $(PY) -m pip install --quiet --upgrade pip
	# Not --quiet: the first install downloads hundreds of MB (torch); pip's lines show it is working.
	$(HEARTBEAT) "installing the Python packages" -- $(PY) -m pip install --progress-bar off -e '.[test,understand]'
	# The Khronos glTF-Validator, used by the asset tests, and three.js for the viewer.
	mkdir -p $(VENV)/node && $(HEARTBEAT) "installing gltf-validator and three.js (npm)" -- npm install --silent --no-audit --no-fund --prefix $(VENV)/node $(GLTF_VALIDATOR) $(THREE)
	# numba compiles the kernels once, here, with progress lines; later runs load them.
	$(PY) -m sketch2scene.warmup
	touch $(STAMP)

# Blender as a Python module, in its own environment: the USD import tests run it in
# a separate process (bpy 4.5 needs Python 3.11).
BLENDER_VENV := .venv-blender
BLENDER_STAMP := $(BLENDER_VENV)/.installed

$(BLENDER_STAMP):
	test -x $(BLENDER_VENV)/bin/python || $(HEARTBEAT) "creating $(BLENDER_VENV)" -- $(PYTHON) -m venv $(BLENDER_VENV)
	$(HEARTBEAT) "installing Blender (bpy)" -- $(BLENDER_VENV)/bin/python -m pip install --progress-bar off bpy==4.5.3
	touch $(BLENDER_STAMP)

# The Debian packages each target uses (Mono, Node.js, Chromium, ...): installed when
# missing as root, else the one command to run is printed and make stops.
system-tools-demo system-tools-test system-tools-bench:
	@bash .ci/system-tools $(@:system-tools-%=%)

demo: system-tools-demo $(STAMP)
	$(VENV)/bin/sketch2scene demo -o build/demo

# One pytest worker per core (TEST_WORKERS=0 runs them in this process); a module's
# tests stay on one worker, so its fixtures are built once.
TEST_WORKERS ?= auto
test: system-tools-test $(STAMP) $(BLENDER_STAMP)
	$(PY) -m pytest -q -n $(TEST_WORKERS) --dist loadscope

# Minutes of hypothesis-driven mutations of bundles, .glb files and scene folders,
# plus the generated fault suite; prints the counts by outcome.
FUZZ_EXAMPLES ?= 2000
fuzz: system-tools-test $(STAMP)
	S2S_FUZZ_EXAMPLES=$(FUZZ_EXAMPLES) $(PY) -m pytest -q -p no:cacheprovider tests/hardening/fuzz

bench: system-tools-bench $(STAMP)
	$(PY) -m pip install --quiet -e '.[test,understand,bench]'
	$(PY) bench/rugged_sweep.py $(if $(PUBLISH),,--out $(BENCH_OUT) --doc $(BENCH_OUT)/benchmarks-rugged.md)
	$(PY) bench/rugged_speed.py --doc $(if $(PUBLISH),docs/benchmarks-rugged-speed.md,$(BENCH_OUT)/benchmarks-rugged-speed.md)
	$(PY) bench/run.py --out $(BENCH_OUT) $(if $(PUBLISH),--publish)
	$(PY) bench/messy_sketches.py $(if $(PUBLISH),,--out $(BENCH_OUT)/messy-sketches.json)
	$(PY) bench/large_world.py --out $(BENCH_OUT) $(if $(PUBLISH),--doc docs/benchmarks-large-worlds.md)

# `make bench` writes under build/bench; `make bench PUBLISH=1` writes the results into
# the source tree too (bench/results/, docs/benchmarks*.md), for a commit.
BENCH_OUT ?= build/bench

bench-smoke: $(STAMP)
	$(PY) bench/run.py --smoke --out $(BENCH_OUT)

codes: $(STAMP)
	$(VENV)/bin/sketch2scene codes --write

# Redraw the example sketches in examples/sketches/ (drawn by code, seeded).
examples: $(STAMP)
	$(PY) -m sketch2scene.synth.sketches examples/sketches

# The Unity package's generated files (the JSON Schemas embedded for its validator, a
# .meta for every file and folder with GUIDs from the path), and the package as a
# tarball for Package Manager's "Add package from tarball".
.PHONY: unity-meta unity-package
unity-meta: $(STAMP)
	$(PY) -m sketch2scene.upm.schemas unity_package
	$(PY) -m sketch2scene.upm.meta unity_package

unity-package: $(STAMP)
	$(PY) -m sketch2scene.upm.pack unity_package -o build

# The README's and docs/gallery.md's pictures, from the example sketches (commit them).
.PHONY: docs-images
docs-images: system-tools-test $(STAMP)
	$(PY) -m sketch2scene.viewer.gallery docs/images --work build/docs-images --doc docs/gallery.md

clean:
	rm -rf build .pytest_cache
