# drumbeat_warnings: the warning set every drumbeat target compiles with.
add_library(drumbeat_warnings INTERFACE)
target_compile_options(drumbeat_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Woverloaded-virtual
  -Wcast-align -Wimplicit-fallthrough -Wmissing-declarations)
if(DRUMBEAT_WERROR)
  target_compile_options(drumbeat_warnings INTERFACE -Werror)
endif()
