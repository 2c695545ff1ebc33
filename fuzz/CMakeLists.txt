# libFuzzer targets, built by the fuzz preset (clang-14, ASan + UBSan, the
# libraries instrumented with -fsanitize=fuzzer-no-link) and run by
# scripts/fuzz.sh. One target per reader of external input.
set(NMC_FUZZ_TARGETS)
function(nmc_fuzz_target name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE nmc::lib)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  set(NMC_FUZZ_TARGETS ${NMC_FUZZ_TARGETS} ${name} PARENT_SCOPE)
endfunction()

nmc_fuzz_target(fuzz_house house_fuzz.cc)
foreach(file dataset questions plans vocab)
  nmc_fuzz_target(fuzz_${file}_json dataset_fuzz.cc)
  target_compile_definitions(fuzz_${file}_json PRIVATE NMC_FUZZ_FILE="${file}.json")
endforeach()
nmc_fuzz_target(fuzz_paths_bin paths_fuzz.cc)
# The trace reader and Table 1's rows are in the LibTorch-free library
# (task/); the episode drawer (eval/, whose other files use LibTorch) and
# the CLI's --set parser are compiled in directly.
nmc_fuzz_target(fuzz_trace trace_fuzz.cc ${PROJECT_SOURCE_DIR}/src/nmc/eval/episode_render.cc)
nmc_fuzz_target(fuzz_table table_fuzz.cc)
nmc_fuzz_target(fuzz_manifest manifest_fuzz.cc)
nmc_fuzz_target(fuzz_config config_fuzz.cc ${PROJECT_SOURCE_DIR}/apps/nmc/common.cc)
target_link_libraries(fuzz_config PRIVATE CLI11::CLI11)
nmc_fuzz_target(fuzz_checkpoint checkpoint_fuzz.cc
                ${PROJECT_SOURCE_DIR}/src/nmc/nn/checkpoint.cc ${PROJECT_SOURCE_DIR}/src/nmc/nn/cnn.cc)
target_link_libraries(fuzz_checkpoint PRIVATE ${TORCH_LIBRARIES})
target_compile_options(fuzz_checkpoint PRIVATE ${TORCH_CXX_FLAGS})

add_custom_target(fuzz_all DEPENDS ${NMC_FUZZ_TARGETS})
