# Scripted tests: each *.cmake file here registers its own ctest entries (h5py layout check,
# command-line behaviour). Debian's interpreter is used: python3 on PATH may lack h5py.
set(DRUMBEAT_PYTHON /usr/bin/python3)
file(GLOB _scripts CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(_s ${_scripts})
  include(${_s})
endforeach()
