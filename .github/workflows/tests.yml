# The test suite on hosted runners: Linux, macOS and Windows.
# The project's own CI runs `make test` on Debian (2 cores, no GPU, no display);
# this workflow is the check for the other systems (see docs/PLATFORMS.md).
# Deselected here: the browser tests (they drive Debian's /usr/bin/chromium) and,
# on Windows, the one test that runs `make demo` (no make there).
name: tests

on:
  push:
  pull_request:
  workflow_dispatch:

jobs:
  test:
    name: ${{ matrix.os }}, Python ${{ matrix.python }}
    runs-on: ${{ matrix.os }}
    timeout-minutes: 60
    strategy:
      fail-fast: false
      matrix:
        os: [ubuntu-latest, macos-latest, windows-latest]
        python: ["3.12"]
    steps:
      - uses: actions/checkout@v4

      - uses: actions/setup-python@v5
        with:
          python-version: ${{ matrix.python }}
          cache: pip

      - name: Mesa EGL/OSMesa and Xvfb (Linux; pyglet's tests run under xvfb-run)
        if: runner.os == 'Linux'
        run: sudo tools/sysdeps.sh gl xvfb

      - name: Mesa's software OpenGL next to python.exe (Windows runners have no GPU)
        if: runner.os == 'Windows'
        uses: f3d-app/install-mesa-windows-action@v1
        with:
          path: ${{ env.pythonLocation }}

      - name: Install inkedu with the test extras
        run: python -m pip install -e ".[test]"

      - name: What inkedu finds here
        run: python -m inkedu doctor

      - name: Tests (Linux, macOS)
        if: runner.os != 'Windows'
        run: python -m pytest -m "not browser"

      - name: Tests (Windows)
        if: runner.os == 'Windows'
        run: python -m pytest -m "not browser" --deselect tests/test_cli.py::test_make_demo_output_exists
