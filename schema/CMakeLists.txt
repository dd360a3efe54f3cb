drumbeat_add_stage(schema)
target_link_libraries(drumbeat_schema
  PUBLIC nlohmann_json::nlohmann_json fmt::fmt
  PRIVATE HDF5::HDF5)
target_compile_definitions(drumbeat_schema PUBLIC DRUMBEAT_VERSION="${PROJECT_VERSION}")
