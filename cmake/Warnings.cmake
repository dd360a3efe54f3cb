# drumbeat_warnings: the warning set every drumbeat target compiles with.
add_library(drumbeat_warnings INTERFACE)
target_compile_options(drumbeat_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Woverloaded-virtual
  -Wcast-align -Wimplicit-fallthrough -Wmissing-declarations)
if(DRUMBEAT_WERROR)
  target_compile_options(drumbeat_warnings INTERFACE -Werror)
endif()
if(DRUMBEAT_NATIVE)
  target_compile_options(drumbeat_warnings INTERFACE -march=native)
endif()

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
