add_executable(nmc main.cc common.cc house_cmd.cc tour.cc bench_cmd.cc data_cmd.cc train_cmd.cc policy_cmd.cc plot_cmd.cc mission_cmd.cc)
target_link_libraries(nmc PRIVATE nmc::lib nmc::nn CLI11::CLI11)
target_include_directories(nmc PRIVATE ${PROJECT_SOURCE_DIR})

if(NMC_BUILD_TESTS)
  # Flag validation of every command group: bad values fail early, naming the flag.
  add_test(NAME cli.flags COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:nmc>)
  set_tests_properties(cli.flags PROPERTIES LABELS unit)
endif()

if(NMC_BUILD_TESTS)
  # Every long job killed twice at random moments, resumed, and checked for
  # half-written files and against an uninterrupted run (tiny preset).
  add_test(NAME crashtest.tiny COMMAND ${PROJECT_SOURCE_DIR}/scripts/crashtest.sh 1)
  set_tests_properties(crashtest.tiny PROPERTIES LABELS integration TIMEOUT 900
                       ENVIRONMENT "CRASH_WORK=${CMAKE_BINARY_DIR}/crashtest")
endif()

if(NMC_BUILD_TESTS)
  # The study report opened in headless Chromium (screenshot, tables and
  # images rendered), over a tiny study made with the shipped models.
  add_test(NAME report.chromium
           COMMAND ${PROJECT_SOURCE_DIR}/scripts/report_check.sh $<TARGET_FILE:nmc>
                   ${CMAKE_BINARY_DIR}/report_check)
  set_tests_properties(report.chromium PROPERTIES LABELS integration TIMEOUT 900)
endif()
