#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The Python package from the source tree into a fresh venv, then tests/python/test_package.py against
# the command line. ctest runs it as `python_package` (not in the sanitizer build: the extension is
# built by pip, not by that preset).
#   tests/python/run.sh GYROGONIO_BINARY SOURCE_DIR WORK_DIR
set -euo pipefail
bin=$1 src=$2 work=$3
rm -rf "$work"
mkdir -p "$work"
# Debian's Python (scripts/install-deps installs python3-venv and python3-dev for the headers).
python=/usr/bin/python3
[ -x "$python" ] || python=python3
"$python" -m venv "$work/venv"
py="$work/venv/bin/python"
"$py" -m pip install -q --disable-pip-version-check numpy pandas
# pip builds the extension with scikit-build-core and nanobind (from PyPI, in an isolated build env).
"$py" -m pip install -q --disable-pip-version-check "$src"
cd "$work"   # so that `import gyrogonio` is the installed package, not the source folder
"$py" -c "import gyrogonio, sys; print('gyrogonio', gyrogonio.__version__, 'from', gyrogonio.__file__)"
doc=$("$py" -c "import gyrogonio, pydoc; print(pydoc.render_doc(gyrogonio.estimate))")
grep -q "robust_tau_motion_s" <<< "$doc"
exec "$py" "$src/tests/python/test_package.py" "$bin" "$src"
