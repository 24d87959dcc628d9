# deckland tests: one GoogleTest binary per area of include/deckland, built
# from every tests/<area>/*_test.cpp (the folders mirror include/deckland).
find_package(GTest REQUIRED)
option(DECKLAND_TEST_UNITY "Build each test area as one unity translation unit" ON)
option(DECKLAND_TEST_HEADERS_ALONE "Compile every public header alone (one TU each)" ON)
include(GoogleTest)

add_library(deckland_test_support INTERFACE)
target_include_directories(deckland_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(deckland_test_support INTERFACE deckland::deckland GTest::gtest GTest::gtest_main)
target_sources(deckland_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/alloc_counter.cpp)

set(DECKLAND_TEST_AREAS core vision estimation control fsm sim adapters top)
foreach(area IN LISTS DECKLAND_TEST_AREAS)
  file(GLOB _srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/*_test.cpp)
  if(NOT _srcs)
    continue()
  endif()
  set(_t deckland_test_${area})
  add_executable(${_t} ${_srcs})
  target_link_libraries(${_t} PRIVATE deckland_test_support)
  # One translation unit per area (DECKLAND_TEST_UNITY): the heavy Eigen and
  # sim templates are instantiated once per binary instead of once per file,
  # which halves the build. Constants several files share live in
  # shared_constants.hpp. The biggest area, top, stays one TU per file.
  if(DECKLAND_TEST_UNITY AND NOT area STREQUAL "top")
    set_target_properties(${_t} PROPERTIES UNITY_BUILD ON UNITY_BUILD_MODE BATCH UNITY_BUILD_BATCH_SIZE 0)
  endif()
  if(area STREQUAL "adapters" OR area STREQUAL "sim")
    if(DECKLAND_HAVE_APRILTAG)
      target_link_libraries(${_t} PRIVATE deckland::apriltag)
      target_compile_definitions(${_t} PRIVATE DECKLAND_TEST_HAVE_APRILTAG=1)
    endif()
  endif()
  # Heap accounting for the "allocates nothing" tests (see alloc_counter.hpp).
  target_compile_definitions(${_t} PRIVATE EIGEN_RUNTIME_NO_MALLOC)
  deckland_warnings(${_t})
  gtest_discover_tests(${_t} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "unit;${area}")
endforeach()

# Every public header compiles on its own: one translation unit per header
# (DECKLAND_TEST_HEADERS_ALONE; the asan workflow leaves it to the others).
if(DECKLAND_TEST_HEADERS_ALONE)
set(_alone_srcs)
foreach(h IN LISTS DECKLAND_HEADERS)
  if(NOT DECKLAND_HAVE_APRILTAG AND (h MATCHES "adapters/" OR h MATCHES "sim/pad_renderer" OR h MATCHES "sim/rendered_camera"))
    continue()
  endif()
  string(MAKE_C_IDENTIFIER "${h}" _id)
  set(_src ${CMAKE_CURRENT_BINARY_DIR}/header_alone/${_id}.cpp)
  file(CONFIGURE OUTPUT ${_src} CONTENT "#include <${h}>\n#include <${h}>  // and twice: include guard\nint deckland_header_alone_${_id}() { return 0; }\n")
  list(APPEND _alone_srcs ${_src})
endforeach()
add_library(deckland_header_alone OBJECT ${_alone_srcs})
target_link_libraries(deckland_header_alone PRIVATE deckland::deckland)
if(DECKLAND_HAVE_APRILTAG)
  target_link_libraries(deckland_header_alone PRIVATE deckland::apriltag)
endif()
set_target_properties(deckland_header_alone PROPERTIES UNITY_BUILD OFF)
deckland_warnings(deckland_header_alone)
endif()

# The installed package works: install into a scratch prefix, then configure and
# build tests/consumer against it with find_package(deckland CONFIG REQUIRED).
add_test(NAME install_and_consume
  COMMAND ${CMAKE_COMMAND}
    -DDECKLAND_BINARY_DIR=${PROJECT_BINARY_DIR}
    -DCONSUMER_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
    -DSCRATCH_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer_scratch
    -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
    -DWITH_APRILTAG=${DECKLAND_HAVE_APRILTAG}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer_test.cmake)
set_tests_properties(install_and_consume PROPERTIES LABELS "package" TIMEOUT 300)

# Optional: issue 8's accuracy check against OpenCV's SQPnP (vision/opencv_peer_test.cpp) as its
# own small executable, only when OpenCV is found (never installed by scripts/install-deps). In
# deckland_test_vision the same file compiles to nothing (it needs DECKLAND_TEST_HAVE_OPENCV).
if(DECKLAND_WITH_OPENCV)
  find_package(OpenCV QUIET COMPONENTS core calib3d)
  if(OpenCV_FOUND)
    add_executable(deckland_test_opencv_peer ${CMAKE_CURRENT_SOURCE_DIR}/vision/opencv_peer_test.cpp)
    target_link_libraries(deckland_test_opencv_peer PRIVATE deckland_test_support opencv_core opencv_calib3d)
    target_compile_definitions(deckland_test_opencv_peer PRIVATE DECKLAND_TEST_HAVE_OPENCV=1)
    deckland_warnings(deckland_test_opencv_peer)
    gtest_discover_tests(deckland_test_opencv_peer DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "unit;vision;opencv")
  endif()
endif()

# The example programs, run as a user would (when they are built).
if(TARGET deckland-sim)
  add_test(NAME deckland_sim_same_seed_same_csv
    COMMAND ${CMAKE_COMMAND} -DSIM=$<TARGET_FILE:deckland-sim> -DOUT=${CMAKE_CURRENT_BINARY_DIR}/sim_csv
      -P ${CMAKE_CURRENT_SOURCE_DIR}/examples/same_csv.cmake)
  add_test(NAME deckland_sim_bad_flag_exits_2
    COMMAND ${CMAKE_COMMAND} "-DCMD=$<TARGET_FILE:deckland-sim>;--drift;fast" -DCODE=2 -DTEXT=--drift
      -P ${CMAKE_CURRENT_SOURCE_DIR}/examples/expect_exit.cmake)
  # the quick start's landing with its plot: exit 0 (plotting included) and landed
  add_test(NAME deckland_sim_default_landing_with_plot
    COMMAND ${CMAKE_COMMAND} "-DCMD=$<TARGET_FILE:deckland-sim>;--quiet;--plot;${CMAKE_CURRENT_BINARY_DIR}/landing.png"
      "-DPATTERN=outcome: landed.*plot written to"
      -P ${CMAKE_CURRENT_SOURCE_DIR}/examples/expect_stdout.cmake)
  add_test(NAME deckland_sim_bad_oracle_exits_2
    COMMAND ${CMAKE_COMMAND} "-DCMD=$<TARGET_FILE:deckland-sim>;--oracle;always" -DCODE=2 -DTEXT=--oracle
      -P ${CMAKE_CURRENT_SOURCE_DIR}/examples/expect_exit.cmake)
  # the deck acceleration predictor switched on: named in the JSON, and the paper's run still lands
  add_test(NAME deckland_sim_accel_predictor
    COMMAND ${CMAKE_COMMAND} "-DCMD=$<TARGET_FILE:deckland-sim>;--accel-predictor;--json"
      "-DPATTERN=\"outcome\":\"landed\".*\"accel_predictor\":true"
      -P ${CMAKE_CURRENT_SOURCE_DIR}/examples/expect_stdout.cmake)
  # the heave filter's second-order deck acceleration model: named in the JSON, and the paper's run still lands
  add_test(NAME deckland_sim_second_order_heave
    COMMAND ${CMAKE_COMMAND} "-DCMD=$<TARGET_FILE:deckland-sim>;--second-order-heave;--json"
      "-DPATTERN=\"outcome\":\"landed\".*\"second_order_heave\":true"
      -P ${CMAKE_CURRENT_SOURCE_DIR}/examples/expect_stdout.cmake)
  # the pad oracle switched on: named in the JSON, and the paper's run still lands
  add_test(NAME deckland_sim_pad_oracle
    COMMAND ${CMAKE_COMMAND} "-DCMD=$<TARGET_FILE:deckland-sim>;--pad-oracle;--json"
      "-DPATTERN=\"outcome\":\"landed\".*\"pad_oracle\":true"
      -P ${CMAKE_CURRENT_SOURCE_DIR}/examples/expect_stdout.cmake)
  # the pad track's retractions reach the JSON: with every fault on, seed 98 retracts one fused pose and lands
  add_test(NAME deckland_sim_pad_retractions
    COMMAND ${CMAKE_COMMAND} "-DCMD=$<TARGET_FILE:deckland-sim>;--seed;98;--sea-state;3;--faults;all;--json"
      "-DPATTERN=\"outcome\":\"landed\".*\"pad_retractions\":[1-9]"
      -P ${CMAKE_CURRENT_SOURCE_DIR}/examples/expect_stdout.cmake)
  # a replay log whose times do not increase is refused, naming its line (it used to fly a still deck)
  add_test(NAME deckland_sim_replay_out_of_order_exits_2
    COMMAND ${CMAKE_COMMAND} "-DCMD=$<TARGET_FILE:deckland-sim>;--replay;${CMAKE_CURRENT_SOURCE_DIR}/examples/replay_out_of_order.csv"
      -DCODE=2 -DTEXT=replay_out_of_order.csv:4 -P ${CMAKE_CURRENT_SOURCE_DIR}/examples/expect_exit.cmake)
  # a log that cannot be written (a full disk) is an error, exit 1
  add_test(NAME deckland_sim_csv_write_failure_exits_1
    COMMAND ${CMAKE_COMMAND} "-DCMD=$<TARGET_FILE:deckland-sim>;--quiet;--csv;/dev/full"
      -DCODE=1 -DTEXT=failed -P ${CMAKE_CURRENT_SOURCE_DIR}/examples/expect_exit.cmake)
  set_tests_properties(deckland_sim_same_seed_same_csv deckland_sim_bad_flag_exits_2 deckland_sim_default_landing_with_plot
    deckland_sim_bad_oracle_exits_2 deckland_sim_accel_predictor deckland_sim_second_order_heave deckland_sim_pad_oracle
    deckland_sim_pad_retractions deckland_sim_replay_out_of_order_exits_2 deckland_sim_csv_write_failure_exits_1
    PROPERTIES LABELS "example")
endif()
if(TARGET deckland-campaign)
  # one landing, its JSON: every run carries the deckland-sim command that flies it again
  add_test(NAME deckland_campaign_json_replay
    COMMAND ${CMAKE_COMMAND} "-DCMD=$<TARGET_FILE:deckland-campaign>;--runs;1;--jobs;1;--quiet;--json;-"
      "-DPATTERN=\"replay\":\"deckland-sim --seed 1 --hs 0.875 --drift 0.2"
      -P ${CMAKE_CURRENT_SOURCE_DIR}/examples/expect_stdout.cmake)
  # a switch of the controller is in the replay command too
  add_test(NAME deckland_campaign_json_replay_second_order_heave
    COMMAND ${CMAKE_COMMAND}
      "-DCMD=$<TARGET_FILE:deckland-campaign>;--runs;1;--jobs;1;--quiet;--second-order-heave;--json;-"
      "-DPATTERN=\"second_order_heave\":true.*\"replay\":\"deckland-sim [^\"]* --second-order-heave\""
      -P ${CMAKE_CURRENT_SOURCE_DIR}/examples/expect_stdout.cmake)
  add_test(NAME deckland_campaign_json_replay_pad_oracle
    COMMAND ${CMAKE_COMMAND}
      "-DCMD=$<TARGET_FILE:deckland-campaign>;--runs;1;--jobs;1;--quiet;--pad-oracle;--json;-"
      "-DPATTERN=\"pad_oracle\":true.*\"replay\":\"deckland-sim [^\"]* --pad-oracle\""
      -P ${CMAKE_CURRENT_SOURCE_DIR}/examples/expect_stdout.cmake)
  # --json - is JSON alone on stdout (the table goes to stderr)
  add_test(NAME deckland_campaign_json_stdout_is_json
    COMMAND ${CMAKE_COMMAND} "-DCMD=$<TARGET_FILE:deckland-campaign>;--runs;1;--jobs;1;--quiet;--json;-"
      "-DPATTERN=^\\{\"landings\":1,"
      -P ${CMAKE_CURRENT_SOURCE_DIR}/examples/expect_stdout.cmake)
  # flags that exclude each other, and a list where one value goes, exit 2 before anything is flown
  add_test(NAME deckland_campaign_wind_and_wind_max_exit_2
    COMMAND ${CMAKE_COMMAND} "-DCMD=$<TARGET_FILE:deckland-campaign>;--wind;0,5;--wind-max;8"
      -DCODE=2 -DTEXT=--wind-max -P ${CMAKE_CURRENT_SOURCE_DIR}/examples/expect_exit.cmake)
  add_test(NAME deckland_campaign_wind_max_list_exits_2
    COMMAND ${CMAKE_COMMAND} "-DCMD=$<TARGET_FILE:deckland-campaign>;--wind-max;1,2"
      -DCODE=2 -DTEXT=--wind-max -P ${CMAKE_CURRENT_SOURCE_DIR}/examples/expect_exit.cmake)
  # an output that cannot be written fails before the landings are flown
  add_test(NAME deckland_campaign_unwritable_json_exits_2
    COMMAND ${CMAKE_COMMAND} "-DCMD=$<TARGET_FILE:deckland-campaign>;--runs;2000;--json;/nonexistent-dir/x.json"
      -DCODE=2 -DTEXT=/nonexistent-dir/x.json -P ${CMAKE_CURRENT_SOURCE_DIR}/examples/expect_exit.cmake)
  set_tests_properties(deckland_campaign_json_replay deckland_campaign_json_replay_second_order_heave
    deckland_campaign_json_replay_pad_oracle deckland_campaign_json_stdout_is_json
    deckland_campaign_wind_and_wind_max_exit_2 deckland_campaign_wind_max_list_exits_2
    deckland_campaign_unwritable_json_exits_2 PROPERTIES LABELS "example")
endif()
if(TARGET deckland-deck-prediction)
  add_test(NAME deckland_deck_prediction_sway COMMAND deckland-deck-prediction --sway --seeds 1 --minutes 2)
  set_tests_properties(deckland_deck_prediction_sway PROPERTIES PASS_REGULAR_EXPRESSION "\n4 +[0-9.]+ [|]" LABELS "example")
  # the longer model on what a landing has (from 20 s in): its header and a sea state 4 row
  add_test(NAME deckland_deck_prediction_long_model
    COMMAND deckland-deck-prediction --model long --skip 20 --seeds 1 --minutes 2)
  set_tests_properties(deckland_deck_prediction_long_model PROPERTIES
    PASS_REGULAR_EXPRESSION "AR[(]64[)], 3.3+ Hz grid.*first 20 s skipped.*\n4 +1[.]875 " LABELS "example")
endif()
