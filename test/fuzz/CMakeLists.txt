# SCR parser fuzzing.
#  (a) Always: rcbc_scr_fuzz_replay, a gtest that feeds every file of corpus/scr/ to the fuzz
#      target (built with the project's compiler, gcc or clang); it runs with the other tests.
#  (b) libFuzzer (clang only): target scr_parser_fuzz, built when the project compiler is
#      clang, or with -DRCBC_LIBFUZZER=ON when clang++ is installed next to gcc. Its runtime
#      is Debian's libclang-rt-14-dev. Run it with a scratch corpus seeded from ours:
#        mkdir -p /tmp/scr_corpus && <build>/test/fuzz/scr_parser_fuzz -max_total_time=120 \
#          /tmp/scr_corpus <repo>/test/fuzz/corpus/scr
#      A crash writes crash-<sha1> in the working directory: fix the bug, then copy that
#      file into corpus/scr/ so the replay test keeps it fixed.
#
# Checkpoint loader fuzzing, the same way: rcbc_checkpoint_fuzz_replay feeds corpus/checkpoint/
# (and freshly written checkpoints) to checkpoint_loader_fuzz.cpp; the libFuzzer binary
# checkpoint_loader_fuzz compiles Checkpoint and Policy (nn + actor_critic) into itself:
#   mkdir -p /tmp/ckpt_corpus && <build>/test/fuzz/checkpoint_loader_fuzz -max_total_time=300 \
#     -rss_limit_mb=1024 /tmp/ckpt_corpus <repo>/test/fuzz/corpus/checkpoint
option(RCBC_LIBFUZZER "Also build the libFuzzer binaries scr_parser_fuzz and checkpoint_loader_fuzz with clang++ (needs libclang-rt-14-dev)" OFF)

set(RCBC_FUZZ_DIR ${CMAKE_CURRENT_SOURCE_DIR})
set(RCBC_FUZZ_CODEC ${PROJECT_SOURCE_DIR}/src/core/torcs/scr_codec.cpp)

# (a) corpus replay as a test
if(RCBC_CORE_ONLY)
  add_executable(rcbc_scr_fuzz_replay ${RCBC_FUZZ_DIR}/scr_fuzz_replay_test.cpp ${RCBC_FUZZ_DIR}/scr_parser_fuzz.cpp)
  target_link_libraries(rcbc_scr_fuzz_replay GTest::gtest_main)
  add_test(NAME rcbc_scr_fuzz_replay COMMAND rcbc_scr_fuzz_replay WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
else()
  catkin_add_gtest(rcbc_scr_fuzz_replay ${RCBC_FUZZ_DIR}/scr_fuzz_replay_test.cpp ${RCBC_FUZZ_DIR}/scr_parser_fuzz.cpp
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  if(TARGET rcbc_scr_fuzz_replay)
    target_link_libraries(rcbc_scr_fuzz_replay gtest_main)
  endif()
endif()
if(TARGET rcbc_scr_fuzz_replay)
  target_link_libraries(rcbc_scr_fuzz_replay rcbc_core)
  target_compile_definitions(rcbc_scr_fuzz_replay PRIVATE RCBC_FUZZ_REPLAY
    RCBC_FUZZ_CORPUS_DIR="${RCBC_FUZZ_DIR}/corpus/scr")
  rcbc_warnings(rcbc_scr_fuzz_replay)
endif()

if(RCBC_CORE_ONLY)
  add_executable(rcbc_checkpoint_fuzz_replay ${RCBC_FUZZ_DIR}/checkpoint_fuzz_replay_test.cpp
    ${RCBC_FUZZ_DIR}/checkpoint_loader_fuzz.cpp)
  target_link_libraries(rcbc_checkpoint_fuzz_replay GTest::gtest_main)
  add_test(NAME rcbc_checkpoint_fuzz_replay COMMAND rcbc_checkpoint_fuzz_replay WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
else()
  catkin_add_gtest(rcbc_checkpoint_fuzz_replay ${RCBC_FUZZ_DIR}/checkpoint_fuzz_replay_test.cpp
    ${RCBC_FUZZ_DIR}/checkpoint_loader_fuzz.cpp WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  if(TARGET rcbc_checkpoint_fuzz_replay)
    target_link_libraries(rcbc_checkpoint_fuzz_replay gtest_main)
  endif()
endif()
if(TARGET rcbc_checkpoint_fuzz_replay)
  target_link_libraries(rcbc_checkpoint_fuzz_replay rcbc_core)
  target_compile_definitions(rcbc_checkpoint_fuzz_replay PRIVATE RCBC_FUZZ_REPLAY
    RCBC_FUZZ_CORPUS_DIR="${RCBC_FUZZ_DIR}/corpus/checkpoint" RCBC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  rcbc_warnings(rcbc_checkpoint_fuzz_replay)
endif()

# (b) libFuzzer binary: the codec is compiled into it so libFuzzer sees its coverage.
set(RCBC_FUZZ_FLAGS -g -O1 -fno-omit-frame-pointer -fsanitize=fuzzer,address,undefined)
if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  add_executable(scr_parser_fuzz ${RCBC_FUZZ_DIR}/scr_parser_fuzz.cpp ${RCBC_FUZZ_CODEC})
  target_include_directories(scr_parser_fuzz PRIVATE ${PROJECT_SOURCE_DIR}/include)
  target_compile_options(scr_parser_fuzz PRIVATE ${RCBC_FUZZ_FLAGS})
  target_link_options(scr_parser_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
elseif(RCBC_LIBFUZZER)
  find_program(RCBC_CLANGXX NAMES clang++ clang++-14)
  if(NOT RCBC_CLANGXX)
    message(FATAL_ERROR "RCBC_LIBFUZZER=ON needs clang++ (Debian packages clang and libclang-rt-14-dev)")
  endif()
  set(_out ${CMAKE_CURRENT_BINARY_DIR}/scr_parser_fuzz)
  add_custom_command(OUTPUT ${_out}
    COMMAND ${RCBC_CLANGXX} -std=c++17 ${RCBC_FUZZ_FLAGS} -I${PROJECT_SOURCE_DIR}/include
            ${RCBC_FUZZ_DIR}/scr_parser_fuzz.cpp ${RCBC_FUZZ_CODEC} -o ${_out}
    DEPENDS ${RCBC_FUZZ_DIR}/scr_parser_fuzz.cpp ${RCBC_FUZZ_CODEC}
            ${PROJECT_SOURCE_DIR}/include/rcbc/torcs/scr_codec.h
    COMMENT "Building the libFuzzer binary scr_parser_fuzz with ${RCBC_CLANGXX}")
  add_custom_target(scr_parser_fuzz ALL DEPENDS ${_out})
endif()

# The checkpoint loader's libFuzzer binary: Checkpoint plus what Policy::load runs.
set(RCBC_FUZZ_CHECKPOINT_SOURCES ${RCBC_FUZZ_DIR}/checkpoint_loader_fuzz.cpp
  ${PROJECT_SOURCE_DIR}/src/core/nn/checkpoint.cpp ${PROJECT_SOURCE_DIR}/src/core/nn/mlp.cpp
  ${PROJECT_SOURCE_DIR}/src/core/nn/distributions.cpp ${PROJECT_SOURCE_DIR}/src/core/nn/running_normalizer.cpp
  ${PROJECT_SOURCE_DIR}/src/core/rl/actor_critic.cpp)
if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  add_executable(checkpoint_loader_fuzz ${RCBC_FUZZ_CHECKPOINT_SOURCES})
  target_include_directories(checkpoint_loader_fuzz PRIVATE ${PROJECT_SOURCE_DIR}/include)
  target_link_libraries(checkpoint_loader_fuzz Eigen3::Eigen)
  target_compile_options(checkpoint_loader_fuzz PRIVATE ${RCBC_FUZZ_FLAGS})
  target_link_options(checkpoint_loader_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
elseif(RCBC_LIBFUZZER)
  set(_out ${CMAKE_CURRENT_BINARY_DIR}/checkpoint_loader_fuzz)
  add_custom_command(OUTPUT ${_out}
    COMMAND ${RCBC_CLANGXX} -std=c++17 ${RCBC_FUZZ_FLAGS} -I${PROJECT_SOURCE_DIR}/include -I${EIGEN3_INCLUDE_DIR}
            ${RCBC_FUZZ_CHECKPOINT_SOURCES} -o ${_out}
    DEPENDS ${RCBC_FUZZ_CHECKPOINT_SOURCES} ${PROJECT_SOURCE_DIR}/include/rcbc/nn/checkpoint.h
            ${PROJECT_SOURCE_DIR}/include/rcbc/rl/actor_critic.h
    COMMENT "Building the libFuzzer binary checkpoint_loader_fuzz with ${RCBC_CLANGXX}")
  add_custom_target(checkpoint_loader_fuzz ALL DEPENDS ${_out})
endif()
