# SPDX-License-Identifier: MIT
# The tool's subcommands (estimate, eval, summarize, noise, calibrate, report), linked into the
# gyrogonio executable; each registers itself with a static Registrar.
target_sources(gyrogonio PRIVATE
  common.cpp results.cpp tables.cpp
  cmd_estimate.cpp estimate_output.cpp cmd_eval.cpp cmd_summarize.cpp cmd_noise.cpp cmd_calibrate.cpp cmd_report.cpp cmd_fit_chain.cpp
  cmd_segment.cpp six_axis.cpp)
target_link_libraries(gyrogonio PRIVATE gyrogonio_io)
target_include_directories(gyrogonio PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
