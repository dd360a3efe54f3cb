if(DRUMBEAT_BUILD_BENCH)
  add_subdirectory(bench)
endif()
