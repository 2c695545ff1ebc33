# The core library: every subsystem folder is compiled into libnmc.
# LibTorch stays out of it: the nn/ and train/ folders form nmc_nn below.
set(NMC_MODULES core sim render env eqa expert task)

set(NMC_SOURCES)
set(NMC_TEST_SOURCES)
foreach(module ${NMC_MODULES})
  file(GLOB module_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/*.cc)
  foreach(f ${module_sources})
    if(f MATCHES "_test\\.cc$")
      list(APPEND NMC_TEST_SOURCES ${f})
    else()
      list(APPEND NMC_SOURCES ${f})
    endif()
  endforeach()
endforeach()

add_library(nmc_lib STATIC ${NMC_SOURCES})
set_target_properties(nmc_lib PROPERTIES OUTPUT_NAME nmc)
target_include_directories(nmc_lib PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(nmc_lib PUBLIC nlohmann_json::nlohmann_json embree
                      Threads::Threads ZLIB::ZLIB PRIVATE PkgConfig::STB)

if(NMC_BUILD_TESTS)
  # One test binary; ctest labels split it into fast unit tests and the
  # slower integration sweeps (1000 generated houses, dataset builds):
  #   ctest --preset release -L unit         # seconds
  #   ctest --preset release -L integration
  set(NMC_INTEGRATION_TESTS
      "GeneratorTest.*:HouseIoTest.GeneratedHousesSurviveTheRoundTrip:DatasetTest.*")
  add_executable(nmc_tests ${NMC_TEST_SOURCES})
  target_link_libraries(nmc_tests PRIVATE nmc_lib GTest::gtest GTest::gtest_main)
  gtest_discover_tests(nmc_tests
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
    TEST_FILTER "-${NMC_INTEGRATION_TESTS}"
    PROPERTIES LABELS unit
    DISCOVERY_TIMEOUT 60)
  gtest_discover_tests(nmc_tests
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
    TEST_FILTER "${NMC_INTEGRATION_TESTS}"
    PROPERTIES LABELS integration
    DISCOVERY_TIMEOUT 60)
endif()

add_library(nmc::lib ALIAS nmc_lib)

# --- Neural networks (LibTorch) --------------------------------------------
# nn/ holds the models, agent/ loads them and runs them as agents (features,
# decompositions of expert paths, the executor), train/ the training loops,
# eval/ the evaluation runners, demo and report.
# They form a second library so that LibTorch's heavy headers (about 20 s a
# file) never reach the simulator, renderer, dataset or planner code; a
# precompiled header keeps their own builds tolerable.

set(NMC_NN_SOURCES)
set(NMC_NN_TEST_SOURCES)
foreach(module nn agent dist train eval)
  file(GLOB module_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/*.cc)
  foreach(f ${module_sources})
    if(f MATCHES "_test\\.cc$")
      list(APPEND NMC_NN_TEST_SOURCES ${f})
    else()
      list(APPEND NMC_NN_SOURCES ${f})
    endif()
  endforeach()
endforeach()
add_library(nmc_nn STATIC ${NMC_NN_SOURCES})
target_link_libraries(nmc_nn PUBLIC nmc_lib ${TORCH_LIBRARIES})
target_compile_options(nmc_nn PUBLIC ${TORCH_CXX_FLAGS})
target_precompile_headers(nmc_nn PRIVATE <torch/torch.h>)
add_library(nmc::nn ALIAS nmc_nn)

if(NMC_BUILD_TESTS AND NMC_NN_TEST_SOURCES)
  add_executable(nmc_nn_tests ${NMC_NN_TEST_SOURCES})
  target_link_libraries(nmc_nn_tests PRIVATE nmc_nn GTest::gtest GTest::gtest_main)
  target_precompile_headers(nmc_nn_tests REUSE_FROM nmc_nn)
  if(CMAKE_POSITION_INDEPENDENT_CODE)
    # The reused header was compiled -fPIC (for the Python module); an
    # executable's default -fPIE would make GCC refuse it.
    set_target_properties(nmc_nn_tests PROPERTIES POSITION_INDEPENDENT_CODE OFF)
    target_compile_options(nmc_nn_tests PRIVATE -fPIC)
  endif()
  # Behaviour cloning to convergence on tiny problems takes 10-40 s a case.
  # OMP_WAIT_POLICY=PASSIVE as the nmc binary sets it (apps/nmc/main.cc):
  # spinning OpenMP threads next to the other test process slow both.
  set(NMC_NN_INTEGRATION_TESTS "BcTest.*:RlTest.*")
  gtest_discover_tests(nmc_nn_tests
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
    TEST_FILTER "-${NMC_NN_INTEGRATION_TESTS}"
    PROPERTIES LABELS unit ENVIRONMENT OMP_WAIT_POLICY=PASSIVE
    DISCOVERY_TIMEOUT 120)
  gtest_discover_tests(nmc_nn_tests
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
    TEST_FILTER "${NMC_NN_INTEGRATION_TESTS}"
    PROPERTIES LABELS integration ENVIRONMENT OMP_WAIT_POLICY=PASSIVE
    DISCOVERY_TIMEOUT 120)
endif()
