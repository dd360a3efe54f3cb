# drumbeat_add_stage(NAME DEPS...) — one library per pipeline stage: public headers under
# <stage>/include/drumbeat/<stage>/, sources in <stage>/src/.
function(drumbeat_add_stage name)
  file(GLOB_RECURSE _src CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
  if(NOT _src) # a stage that has no code yet still exists as a target
    set(_src ${CMAKE_CURRENT_BINARY_DIR}/empty_${name}.cpp)
    file(WRITE ${_src} "// stage ${name} has no sources yet\n")
  endif()
  add_library(drumbeat_${name} STATIC ${_src})
  add_library(drumbeat::${name} ALIAS drumbeat_${name})
  target_include_directories(drumbeat_${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                              PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(drumbeat_${name} PRIVATE drumbeat_warnings)
  set_target_properties(drumbeat_${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endfunction()
