# gyrogonio_io: CSV and trial input, calibration files, atomic output. Used by the tool and its tests.
add_library(gyrogonio_io STATIC csv.cpp trial.cpp calibration.cpp output.cpp state_json.cpp)
target_include_directories(gyrogonio_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(gyrogonio_io PUBLIC gyrogonio::gyrogonio fmt::fmt PRIVATE gyrogonio_warnings)
