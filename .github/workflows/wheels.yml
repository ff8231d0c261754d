# Release wheels and the sdist, for when the repository is public (it cannot run on the machine
# opah is developed on; `actionlint` checks it there). One abi3 wheel per platform serves
# CPython 3.10 and later (rust/python/Cargo.toml's default feature). Each wheel that the
# runner can execute is installed into a fresh venv without Rust and runs `opah --version` and
# `opah plan`. A tag v* publishes everything to PyPI by trusted publishing (no token stored).
name: wheels

on:
  push:
    tags: ["v*"]
  pull_request:
    paths:
      - "rust/**"
      - "python/**"
      - "Cargo.*"
      - "pyproject.toml"
      - ".github/workflows/wheels.yml"
  workflow_dispatch:

permissions:
  contents: read

jobs:
  linux:
    runs-on: ${{ matrix.runner }}
    strategy:
      fail-fast: false
      matrix:
        include:
          - runner: ubuntu-24.04
            target: x86_64
          - runner: ubuntu-24.04-arm
            target: aarch64
    steps:
      - uses: actions/checkout@v4
      - uses: actions/setup-python@v5
        with:
          python-version: "3.12"
      - name: Build the wheel (manylinux_2_28)
        uses: PyO3/maturin-action@v1
        with:
          target: ${{ matrix.target }}
          manylinux: "2_28"
          args: --release --out dist
      - name: Install it without Rust and plan
        run: |
          python -m venv /tmp/try
          /tmp/try/bin/python -m pip install dist/*.whl
          cd /tmp && env PATH=/tmp/try/bin:/usr/bin:/bin opah --version
          cd /tmp && env PATH=/tmp/try/bin:/usr/bin:/bin opah plan --out /tmp/plan
      - uses: actions/upload-artifact@v4
        with:
          name: wheel-linux-${{ matrix.target }}
          path: dist

  macos:
    runs-on: ${{ matrix.runner }}
    strategy:
      fail-fast: false
      matrix:
        include:
          - runner: macos-15-intel
            target: x86_64
          - runner: macos-14
            target: aarch64
    steps:
      - uses: actions/checkout@v4
      - uses: actions/setup-python@v5
        with:
          python-version: "3.12"
      - name: Build the wheel
        uses: PyO3/maturin-action@v1
        with:
          target: ${{ matrix.target }}
          args: --release --out dist
      - name: Install it and plan
        run: |
          python -m venv /tmp/try
          /tmp/try/bin/python -m pip install dist/*.whl
          cd /tmp && /tmp/try/bin/opah --version
          cd /tmp && /tmp/try/bin/opah plan --out /tmp/plan
      - uses: actions/upload-artifact@v4
        with:
          name: wheel-macos-${{ matrix.target }}
          path: dist

  windows:
    runs-on: windows-latest
    steps:
      - uses: actions/checkout@v4
      - uses: actions/setup-python@v5
        with:
          python-version: "3.12"
          architecture: x64
      - name: Build the wheel
        uses: PyO3/maturin-action@v1
        with:
          target: x64
          args: --release --out dist
      - name: Install it and plan
        shell: bash
        run: |
          python -m venv "$RUNNER_TEMP/try"
          "$RUNNER_TEMP/try/Scripts/python" -m pip install dist/*.whl
          cd "$RUNNER_TEMP" && "$RUNNER_TEMP/try/Scripts/opah" --version
          cd "$RUNNER_TEMP" && "$RUNNER_TEMP/try/Scripts/opah" plan --out "$RUNNER_TEMP/plan"
      - uses: actions/upload-artifact@v4
        with:
          name: wheel-windows-x64
          path: dist

  sdist:
    runs-on: ubuntu-24.04
    steps:
      - uses: actions/checkout@v4
      - name: Build the sdist
        uses: PyO3/maturin-action@v1
        with:
          command: sdist
          args: --out dist
      - uses: actions/upload-artifact@v4
        with:
          name: sdist
          path: dist

  publish:
    if: startsWith(github.ref, 'refs/tags/v')
    needs: [linux, macos, windows, sdist]
    runs-on: ubuntu-24.04
    environment: pypi
    permissions:
      id-token: write
    steps:
      - uses: actions/download-artifact@v4
        with:
          path: dist
          merge-multiple: true
      - uses: pypa/gh-action-pypi-publish@release/v1
