#!/usr/bin/env bash
# Debian 12 packages the build and the tests need. The one list, used by README and .ci/run.
set -euo pipefail
SUDO=""; [ "$(id -u)" = 0 ] || SUDO=sudo
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends \
  cmake make g++ libgtest-dev libgmock-dev libcli11-dev python3 clang-14 libclang-rt-14-dev \
  python3-dev python3-numpy python3-pybind11 pybind11-dev python3-pytest python3-setuptools python3-venv \
  python3-meshio python3-distributed blender emscripten chromium >/dev/null
# the web tests' npm packages (three, puppeteer-core, draco3d), exactly as web/package-lock.json pins them
npm ci --prefix "$(dirname "$0")/../web" --no-audit --no-fund >/dev/null
