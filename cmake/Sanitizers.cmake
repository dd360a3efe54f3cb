# DRUMBEAT_SANITIZE: build everything with AddressSanitizer and UndefinedBehaviorSanitizer, for the
# sanitizer pass of the tests (`tools/test --sanitize`, build folder build-asan). Every target of
# the project gets the flags (compile and link), so the libraries, programs and test suites are all
# instrumented. UBSan stops at the first report (-fno-sanitize-recover), so a finding fails the test
# that triggered it instead of scrolling past in its output.
option(DRUMBEAT_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
if(DRUMBEAT_SANITIZE)
  set(_drumbeat_sanitize_flags -fsanitize=address,undefined -fno-sanitize-recover=undefined
                               -fno-omit-frame-pointer)
  add_compile_options(${_drumbeat_sanitize_flags})
  add_link_options(${_drumbeat_sanitize_flags})
endif()
