# inkedu: two commands do all set-up.
#   make demo   the bundled meshes in every mode -> out/demo_compare.png, and in the
#               paper / line / wash styles -> out/demo_styles.png (the README's hero figure)
#   make test   run the test suite (unit, render, notebooks, browser)
# Each target bootstraps what it needs: Debian GL libraries (apt-get as root,
# otherwise the exact command is printed) and a .venv with inkedu installed editable.
# Without apt-get (macOS, other Linux) or with INKEDU_NO_APT=1 the Debian step
# prints one line and is skipped.  Without make (Windows):
#   python -m pip install -e ".[test]"; python -m inkedu demo; python -m pytest

PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.inkedu-installed
PYTEST_ARGS ?=

.PHONY: demo test lint lab notebooks html bench mutants sysdeps-gl sysdeps-browser sysdeps-test venv data clean help

help:
	@echo "make demo    every mode -> out/demo_compare.png, paper/line/wash -> out/demo_styles.png"
	@echo "make test    run all tests (installs what they need), after make lint"
	@echo "make lint    ruff check of the package (tutorial sources included), tests, benchmarks, tools"
	@echo "make lab     open JupyterLab on notebooks/ (the tutorials, inkedu/tutorials)"
	@echo "make notebooks  write each tutorial .ipynb from its .py source (stable cell ids, no outputs)"
	@echo "make html    execute the tutorials and write them as HTML with outputs to out/site/"
	@echo "make bench   curvature and renderer benchmarks (ratios against peers)"
	@echo "make mutants mutation check: do the tests catch tools/mutant_list.py's mistakes? (minutes)"

sysdeps-gl:
	@tools/sysdeps.sh gl

sysdeps-browser:
	@tools/sysdeps.sh browser

# everything the tests use: EGL/OSMesa, Chromium, Xvfb for the pyglet backend
sysdeps-test:
	@tools/sysdeps.sh gl browser xvfb

$(STAMP): pyproject.toml
	@test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q -e ".[test]"
	$(PY) -m ipykernel install --sys-prefix --name python3 --display-name "Python 3 (ipykernel)" >/dev/null
	@touch $@

venv: $(STAMP)

demo: sysdeps-gl $(STAMP)
	@mkdir -p out
	$(PY) -m inkedu render rock --mode radial --style wash --size 768 --force -o out/demo.png
	$(PY) -m inkedu demo --force -o out/demo_compare.png

# inkedu/ includes the tutorials' .py sources (inkedu/tutorials, linked as notebooks/)
lint: $(STAMP)
	$(VENV)/bin/ruff check inkedu tests bench tools data

test: sysdeps-test $(STAMP) lint
	@$(PY) -m pytest $(PYTEST_ARGS); rc=$$?; \
	if [ $$rc -eq 5 ]; then echo "make test: pytest collected no tests"; exit 0; fi; exit $$rc

lab: sysdeps-gl $(STAMP)
	$(VENV)/bin/jupyter lab notebooks/ $$([ "$$(id -u)" -eq 0 ] && echo --allow-root)

notebooks: $(STAMP)
	$(PY) tools/notebooks.py

html: sysdeps-gl $(STAMP)
	$(PY) tools/build_site.py --out out/site

bench: sysdeps-gl $(STAMP)
	$(PY) -m pip install -q -e ".[test,bench]"
	$(PY) bench/curvature.py
	$(PY) bench/render.py
	$(PY) bench/look.py

# not part of make test (CI): applies each mutant of tools/mutant_list.py to a temporary
# copy and runs its tests; MUTANTS_ARGS="--jobs 2" or "--only 'shader-*'" to narrow it
MUTANTS_ARGS ?= --jobs 1
mutants: sysdeps-test $(STAMP)
	$(PY) tools/mutants.py $(MUTANTS_ARGS)

data: $(STAMP)
	$(PY) data/make_meshes.py

clean:
	rm -rf out artifacts .pytest_cache
