# DRUMBEAT_NATIVE (opt-in, OFF): compile every target for the build machine's CPU. The default
# build stays portable; the engine's hot loops carry function clones for the wider vector units.
option(DRUMBEAT_NATIVE "Compile for the build machine's CPU (-march=native)" OFF)
if(DRUMBEAT_NATIVE)
  add_compile_options(-march=native)
endif()
