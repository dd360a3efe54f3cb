# Run-file compression (docs/SCENE_FORMAT.md output.compression): a setting whose HDF5 plugin
# cannot be loaded (HDF5_PLUGIN_PATH pointing at an empty directory) is refused at the key with
# exit 2, before anything runs; an unknown --compression of drumbeat-record likewise; the sample
# run, written with the default setting, decodes in plain h5dump (no HDF5_PLUGIN_PATH).
set(_expect ${CMAKE_CURRENT_LIST_DIR}/expect_exit.cmake)
set(_no_plugins ${CMAKE_CURRENT_BINARY_DIR}/no_hdf5_plugins)
file(MAKE_DIRECTORY ${_no_plugins})

add_test(NAME cli:compression:plugin-missing
         COMMAND ${CMAKE_COMMAND}
                 "-DCMD=$<TARGET_FILE:drumbeat-sim>;${PROJECT_SOURCE_DIR}/tests/scenes/tiny-drum.json;--check;--set;output.compression=lz4"
                 -DRC=2 "-DMATCH=/output/compression.*HDF5 filter 32004.*not available" -P ${_expect})
add_test(NAME cli:compression:blosc-missing
         COMMAND ${CMAKE_COMMAND}
                 "-DCMD=$<TARGET_FILE:drumbeat-sim>;${PROJECT_SOURCE_DIR}/tests/scenes/tiny-drum.json;--check;--set;output.compression=blosc-zstd"
                 -DRC=2 "-DMATCH=/output/compression.*HDF5 filter 32001" -P ${_expect})
set_tests_properties(cli:compression:plugin-missing cli:compression:blosc-missing PROPERTIES
  ENVIRONMENT "HDF5_PLUGIN_PATH=${_no_plugins}" LABELS "integration;cli" TIMEOUT 60)

add_test(NAME cli:compression:record-unknown
         COMMAND ${CMAKE_COMMAND}
                 "-DCMD=$<TARGET_FILE:drumbeat-record>;--listen;ipc://${CMAKE_CURRENT_BINARY_DIR}/unused.ipc;--out;${CMAKE_CURRENT_BINARY_DIR}/unused.h5;--compression;zip"
                 -DRC=2 "-DMATCH=--compression: unknown compression \"zip\"; allowed: none" -P ${_expect})
set_tests_properties(cli:compression:record-unknown PROPERTIES LABELS "integration;cli" TIMEOUT 60)

# (found here too: this file is included before h5py_layout.cmake, which finds it as well)
find_program(DRUMBEAT_H5DUMP h5dump)
if(DRUMBEAT_H5DUMP)
  add_test(NAME scripts:integration:h5_layout_h5dump_data
           COMMAND ${DRUMBEAT_H5DUMP} -d /events/energy -d /events/position -d /frames/velocity
                   ${CMAKE_CURRENT_BINARY_DIR}/sample_run.h5)
  set_tests_properties(scripts:integration:h5_layout_h5dump_data PROPERTIES
    FIXTURES_REQUIRED drumbeat_sample_run LABELS "integration;schema" TIMEOUT 60
    FAIL_REGULAR_EXPRESSION "error|unable")
endif()

# drumbeat-analyze repack: the sample run (default compression) to none and to blosc-zstd and
# back; h5diff finds no difference in any dataset's decoded values (repack_check.cmake).
find_program(DRUMBEAT_H5DIFF h5diff)
if(DRUMBEAT_H5DIFF)
  add_test(NAME cli:compression:repack-h5diff
           COMMAND ${CMAKE_COMMAND} -DANALYZE=$<TARGET_FILE:drumbeat-analyze>
                   -DH5DIFF=${DRUMBEAT_H5DIFF} -DIN=${CMAKE_CURRENT_BINARY_DIR}/sample_run.h5
                   -DWORK=${CMAKE_CURRENT_BINARY_DIR}/repack
                   -P ${CMAKE_CURRENT_LIST_DIR}/repack_check.cmake)
  set_tests_properties(cli:compression:repack-h5diff PROPERTIES
    FIXTURES_REQUIRED drumbeat_sample_run LABELS "integration;cli" TIMEOUT 120)
endif()
