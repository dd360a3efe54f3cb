# The analyzer sees only the schema and the log: it must never link drumbeat::sim.
drumbeat_add_stage(analyzer)
target_link_libraries(drumbeat_analyzer PUBLIC drumbeat::schema drumbeat::recorder)

# drumbeat-analyze: info|rrte|si|lacey|spectrum|timeseries|compare|live|serve (docs/ANALYZER_CLI.md).
file(GLOB _app CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/app/*.cpp)
add_executable(drumbeat-analyze ${_app})
target_link_libraries(drumbeat-analyze PRIVATE drumbeat::analyzer CLI11::CLI11 fmt::fmt
                      nlohmann_json::nlohmann_json drumbeat_warnings)
