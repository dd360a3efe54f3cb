# The analyzer sees only the schema and the log: it must never link drumbeat::sim.
drumbeat_add_stage(analyzer)
target_link_libraries(drumbeat_analyzer PUBLIC drumbeat::schema drumbeat::recorder)
