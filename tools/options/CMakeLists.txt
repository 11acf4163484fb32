# SPDX-License-Identifier: MIT
# The options layer every area of the tool stands on (cli, bridge, sim; the Python module and the
# config fuzzer too): input and method options, the one resolve step, --config files, exit codes and
# Error, the subcommand builder (docs/architecture.md).
include(${CMAKE_CURRENT_LIST_DIR}/sources.cmake)
target_sources(gyrogonio PRIVATE ${GYROGONIO_OPTIONS_SOURCES})
