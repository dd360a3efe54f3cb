drumbeat_add_stage(schema)
# liblz4 decodes the LZ4 chunks of the replay's reading threads (h5_chunk_reader.hpp).
find_library(DRUMBEAT_LZ4_LIBRARY lz4 REQUIRED)
find_path(DRUMBEAT_LZ4_INCLUDE lz4.h REQUIRED)
target_include_directories(drumbeat_schema PRIVATE ${DRUMBEAT_LZ4_INCLUDE})
target_link_libraries(drumbeat_schema
  PUBLIC nlohmann_json::nlohmann_json fmt::fmt
  PRIVATE HDF5::HDF5 ${DRUMBEAT_LZ4_LIBRARY})
target_compile_definitions(drumbeat_schema PUBLIC DRUMBEAT_VERSION="${PROJECT_VERSION}")
