# SPDX-License-Identifier: MIT
# Sourced by compare_trees.sh and time_trees.sh: builds bench/instr_count.cpp against
# `git archive OLD_REV include` ($work/ic_old) and against NEW_INCLUDE_DIR ($work/ic_new), as the
# CLI is built (-O3 -DNDEBUG, no -march). Sets $work, a temporary folder removed at exit.
#   build_trees REPO OLD_REV NEW_INCLUDE_DIR
build_trees() {
  local repo=$1 old_rev=$2 new_inc=$3 tree inc
  work=$(mktemp -d)
  trap 'rm -rf "$work"' EXIT
  mkdir -p "$work/old"
  git -C "$repo" archive "$old_rev" include | tar -x -C "$work/old"
  for tree in old new; do
    inc=$([[ $tree = old ]] && echo "$work/old/include" || echo "$new_inc")
    g++ -std=c++20 -O3 -DNDEBUG -I "$inc" -I /usr/include/eigen3 "$repo/bench/instr_count.cpp" -o "$work/ic_$tree"
  done
}
