# SPDX-License-Identifier: MIT
# gyrogonio_io: CSV and trial input (plain or gzip), LCM logs, calibration files, the input/output
# guard and atomic output. Used by the tool and its tests.
find_package(ZLIB REQUIRED)  # Debian: zlib1g-dev (scripts/install-deps)
add_library(gyrogonio_io STATIC csv.cpp trial.cpp plausibility.cpp calibration.cpp output.cpp lcmlog.cpp guard.cpp state_json.cpp sto.cpp)
target_include_directories(gyrogonio_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(gyrogonio_io PUBLIC gyrogonio::gyrogonio fmt::fmt PRIVATE ZLIB::ZLIB gyrogonio_warnings)
