drumbeat_add_stage(recorder)
target_link_libraries(drumbeat_recorder
  PUBLIC drumbeat::schema
  PRIVATE cppzmq Threads::Threads)
