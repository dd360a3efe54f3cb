# HDF5 layout checks (docs/HDF5_LAYOUT.md): a small program writes a sample run, then h5py
# (tests/scripts/check_h5_layout.py, Debian's /usr/bin/python3) and `h5dump -H` read it.
add_executable(drumbeat_write_sample_run ${CMAKE_CURRENT_LIST_DIR}/write_sample_run.cpp)
target_link_libraries(drumbeat_write_sample_run PRIVATE drumbeat::schema drumbeat_warnings)

set(_sample ${CMAKE_CURRENT_BINARY_DIR}/sample_run.h5)
set(_sample_events 35017) # 5000 + 17 + 30000, as written by write_sample_run.cpp

add_test(NAME scripts:integration:h5_layout_write
         COMMAND drumbeat_write_sample_run ${_sample})
set_tests_properties(scripts:integration:h5_layout_write PROPERTIES
  FIXTURES_SETUP drumbeat_sample_run LABELS "integration;schema" TIMEOUT 60)

add_test(NAME scripts:integration:h5_layout_h5py
         COMMAND ${DRUMBEAT_PYTHON} ${CMAKE_CURRENT_LIST_DIR}/check_h5_layout.py ${_sample}
                 --events ${_sample_events})
set_tests_properties(scripts:integration:h5_layout_h5py PROPERTIES
  FIXTURES_REQUIRED drumbeat_sample_run LABELS "integration;schema" TIMEOUT 60)

find_program(DRUMBEAT_H5DUMP h5dump)
if(DRUMBEAT_H5DUMP)
  add_test(NAME scripts:integration:h5_layout_h5dump COMMAND ${DRUMBEAT_H5DUMP} -H ${_sample})
  set_tests_properties(scripts:integration:h5_layout_h5dump PROPERTIES
    FIXTURES_REQUIRED drumbeat_sample_run LABELS "integration;schema" TIMEOUT 60)
else()
  message(STATUS "h5dump not found (Debian hdf5-tools): the h5dump layout test is skipped")
endif()
