# tests/fuzz — libFuzzer harnesses (clang++ only; the `fuzz` preset builds them).
#
#   fuzz_fusion        planar pose + multi-tag fusion         (fuzz_fusion.hpp)
#   fuzz_heave_filter  HeaveFilter, DeckPredictor, DeckAccelPredictor, PadTracker (fuzz_heave_filter.hpp)
#   fuzz_controller    LandingController from a byte stream   (fuzz_controller.hpp)
#   fuzz_seed_gen      writes the seed corpora under corpus/  (not a fuzzer)
#
# ctest (label `fuzz`): `<harness>` fuzzes for DECKLAND_FUZZ_SECONDS on a copy
# of corpus/<harness>/ kept in this build directory (never in the source tree)
# and fails on any crash, sanitizer report, check failure, timeout or OOM;
# `<harness>_replay` runs every seed and every file of regressions/<harness>/ once.
# See README.md.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "DECKLAND_BUILD_FUZZERS needs clang++ (libFuzzer); use the fuzz preset")
endif()

set(DECKLAND_FUZZ_SECONDS 60 CACHE STRING "Seconds each libFuzzer harness runs under ctest")
if(NOT DECKLAND_FUZZ_SECONDS MATCHES "^[0-9]+$")
  message(FATAL_ERROR "DECKLAND_FUZZ_SECONDS must be a whole number of seconds, not '${DECKLAND_FUZZ_SECONDS}'")
endif()

# The top level enables testing only with DECKLAND_BUILD_TESTS, which the fuzz
# preset turns off: enable it here and point the build root's test file at this
# directory, so that `ctest --preset fuzz` (run in build/fuzz) finds the tests.
if(NOT CMAKE_TESTING_ENABLED)
  enable_testing()
  file(RELATIVE_PATH _fuzz_rel ${CMAKE_BINARY_DIR} ${CMAKE_CURRENT_BINARY_DIR})
  file(WRITE ${CMAKE_BINARY_DIR}/CTestTestfile.cmake
    "# Written by tests/fuzz/CMakeLists.txt (testing is not enabled at the top level).\nsubdirs(\"${_fuzz_rel}\")\n")
endif()

# UBSan's object-size, alignment, null and pointer-overflow checks make the
# Eigen-heavy harnesses ~10x slower (fusion: 17.6 ms instead of 1.8 ms per input,
# CPU time) and find nothing ASan would not: object sizes are ASan's job, a null
# dereference crashes anyway. Set this to "" for the whole `undefined` group.
set(DECKLAND_FUZZ_UBSAN_EXCLUDE "object-size,alignment,null,pointer-overflow" CACHE STRING
  "UBSan checks left out of the fuzz builds (comma-separated; empty = all of -fsanitize=undefined)")
set(_fuzz_sanitizers -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
if(DECKLAND_FUZZ_UBSAN_EXCLUDE)
  list(APPEND _fuzz_sanitizers -fno-sanitize=${DECKLAND_FUZZ_UBSAN_EXCLUDE})
endif()

function(deckland_fuzz_target target)
  target_link_libraries(${target} PRIVATE deckland::deckland)
  # DECKLAND_ASSERT on: a broken precondition inside the library is a finding too.
  target_compile_definitions(${target} PRIVATE DECKLAND_ENABLE_ASSERTS _GLIBCXX_ASSERTIONS)
  deckland_warnings(${target})
endfunction()

set(DECKLAND_FUZZ_HARNESSES fuzz_fusion fuzz_heave_filter fuzz_controller)
foreach(h IN LISTS DECKLAND_FUZZ_HARNESSES)
  add_executable(${h} ${h}.cpp)
  deckland_fuzz_target(${h})
  target_compile_options(${h} PRIVATE -fsanitize=fuzzer ${_fuzz_sanitizers})
  target_link_options(${h} PRIVATE -fsanitize=fuzzer ${_fuzz_sanitizers})
  # The same harness printing every decoded call (replay a file to see what it does).
  add_executable(${h}_trace EXCLUDE_FROM_ALL ${h}.cpp)  # build on demand: make ${h}_trace
  deckland_fuzz_target(${h}_trace)
  target_compile_definitions(${h}_trace PRIVATE DECKLAND_FUZZ_TRACE)
  target_compile_options(${h}_trace PRIVATE -fsanitize=fuzzer ${_fuzz_sanitizers})
  target_link_options(${h}_trace PRIVATE -fsanitize=fuzzer ${_fuzz_sanitizers})
endforeach()

add_executable(fuzz_seed_gen fuzz_seed_gen.cpp)
deckland_fuzz_target(fuzz_seed_gen)
target_compile_options(fuzz_seed_gen PRIVATE ${_fuzz_sanitizers})
target_link_options(fuzz_seed_gen PRIVATE ${_fuzz_sanitizers})

math(EXPR _fuzz_timeout "${DECKLAND_FUZZ_SECONDS} * 2 + 120")
foreach(h IN LISTS DECKLAND_FUZZ_HARNESSES)
  set(_dict ${CMAKE_CURRENT_SOURCE_DIR}/dict/${h}.dict)
  if(NOT EXISTS ${_dict})
    set(_dict "")
  endif()
  add_test(NAME ${h}
    COMMAND ${CMAKE_COMMAND}
      -DMODE=fuzz
      -DFUZZER=$<TARGET_FILE:${h}>
      -DSEEDS=${CMAKE_CURRENT_SOURCE_DIR}/corpus/${h}
      -DWORK=${CMAKE_CURRENT_BINARY_DIR}/work/${h}
      -DSECONDS=${DECKLAND_FUZZ_SECONDS}
      -DDICT=${_dict}
      -P ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzzer.cmake)
  set_tests_properties(${h} PROPERTIES LABELS "fuzz" TIMEOUT ${_fuzz_timeout})
  add_test(NAME ${h}_replay
    COMMAND ${CMAKE_COMMAND}
      -DMODE=replay
      -DFUZZER=$<TARGET_FILE:${h}>
      -DSEEDS=${CMAKE_CURRENT_SOURCE_DIR}/corpus/${h}
      -DREGRESSIONS=${CMAKE_CURRENT_SOURCE_DIR}/regressions/${h}
      -DWORK=${CMAKE_CURRENT_BINARY_DIR}/work/${h}
      -P ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzzer.cmake)
  set_tests_properties(${h}_replay PROPERTIES LABELS "fuzz" TIMEOUT 300)
endforeach()
