#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Installs this build into a scratch prefix and runs the installed gyrogonio with no
# LD_LIBRARY_PATH: `--version`, `replay` of a trial into a file:// log, `bridge` on it and
# `estimate` of the log (all load liblcm). Fails if the binary cannot find liblcm.so (the
# loader's exit 127).
#   installed_binary.sh CMAKE BUILD_DIR WORK_DIR TRIAL
set -euo pipefail
cmake=$1 build=$2 work=$3 trial=$4
rm -rf "$work"
mkdir -p "$work"
"$cmake" --install "$build" --prefix "$work/prefix" >"$work/install.log"
exe="$work/prefix/bin/gyrogonio"
[ -x "$exe" ] || { echo "installed_binary.sh: $exe was not installed" >&2; exit 1; }
unset LD_LIBRARY_PATH
"$exe" --version
"$exe" replay "$trial" --speed 0 --time-base trial --lcm-url "file://$work/raw.lcmlog?mode=w" -q
"$exe" bridge --lcm-url "file://$work/raw.lcmlog?mode=r&speed=0" --publish-url "file://$work/est.lcmlog?mode=w" -q
[ -s "$work/est.lcmlog" ] || { echo "installed_binary.sh: the bridge wrote no estimates" >&2; exit 1; }
rows=$("$exe" estimate "$work/raw.lcmlog" | wc -l)
[ "$rows" -gt 100 ] || { echo "installed_binary.sh: estimate on the replayed log gave $rows lines" >&2; exit 1; }
echo "installed_binary.sh: the installed gyrogonio ran replay, bridge and estimate (.lcmlog, $rows lines) without LD_LIBRARY_PATH"
