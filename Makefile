# Two commands on a fresh machine: `make demo` and `make test`. Each creates .venv/
# and installs what it needs, once (the stamp is keyed to pyproject.toml).
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

.PHONY: demo test bench bench-smoke codes examples clean

GLTF_VALIDATOR := gltf-validator@2.0.0-dev.3.10

$(STAMP): pyproject.toml Makefile
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[test,understand]'
	# The Khronos glTF-Validator, used by the asset tests.
	mkdir -p $(VENV)/node && npm install --silent --no-audit --no-fund --prefix $(VENV)/node $(GLTF_VALIDATOR)
	touch $(STAMP)

# Blender as a Python module, in its own environment: the USD import tests run it in
# a separate process (bpy 4.5 needs Python 3.11).
BLENDER_VENV := .venv-blender
BLENDER_STAMP := $(BLENDER_VENV)/.installed

$(BLENDER_STAMP):
	test -x $(BLENDER_VENV)/bin/python || $(PYTHON) -m venv $(BLENDER_VENV)
	$(BLENDER_VENV)/bin/python -m pip install --quiet bpy==4.5.3
	touch $(BLENDER_STAMP)

demo: $(STAMP)
	$(VENV)/bin/sketch2scene demo -o build/demo

test: $(STAMP) $(BLENDER_STAMP)
	$(PY) -m pytest -q

bench: $(STAMP)
	@ldconfig -p | grep -q libusb-1.0 || (apt-get update -qq && apt-get install -y -qq libusb-1.0-0)
	$(PY) -m pip install --quiet -e '.[test,understand,bench]'
	$(PY) bench/run.py
	$(PY) bench/rugged_sweep.py
	$(PY) bench/messy_sketches.py

bench-smoke: $(STAMP)
	$(PY) bench/run.py --smoke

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

clean:
	rm -rf build .pytest_cache
