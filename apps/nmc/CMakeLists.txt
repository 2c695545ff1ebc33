add_executable(nmc main.cc common.cc house_cmd.cc tour.cc bench_cmd.cc data_cmd.cc train_cmd.cc policy_cmd.cc plot_cmd.cc mission_cmd.cc settings_cmd.cc dist_cmd.cc)
target_link_libraries(nmc PRIVATE nmc::lib nmc::nn CLI11::CLI11)
target_include_directories(nmc PRIVATE ${PROJECT_SOURCE_DIR})
# A build tree's nmc finds the shipped models of its source tree from any
# folder; an installed one finds <prefix>/share/nmc/models (ResolveModelsDir).
target_compile_definitions(nmc PRIVATE NMC_SOURCE_MODELS_DIR="${PROJECT_SOURCE_DIR}/models"
                                       NMC_VERSION="${PROJECT_VERSION}")
install(TARGETS nmc RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/models/ DESTINATION ${CMAKE_INSTALL_DATADIR}/nmc/models)

if(NMC_BUILD_TESTS)
  # Flag validation of every command group: bad values fail early, naming the flag.
  add_test(NAME cli.flags COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:nmc>)
  set_tests_properties(cli.flags PROPERTIES LABELS unit)
  add_test(NAME cli.files COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_files_test.sh $<TARGET_FILE:nmc> ${PROJECT_SOURCE_DIR})
  set_tests_properties(cli.files PROPERTIES LABELS unit)
  # The shipped models on unseen houses, and the ceiling table on them.
  add_test(NAME cli.shipped COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_shipped_test.sh $<TARGET_FILE:nmc> ${PROJECT_SOURCE_DIR})
  set_tests_properties(cli.shipped PROPERTIES LABELS integration)
  # cmake --install into a temporary prefix; the installed demo run from
  # another folder finds the installed models.
  add_test(NAME install.demo COMMAND ${PROJECT_SOURCE_DIR}/scripts/install_test.sh ${CMAKE_BINARY_DIR})
  set_tests_properties(install.demo PROPERTIES LABELS unit)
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
  # images rendered), over a tiny study with quickly trained models.
  add_test(NAME report.chromium
           COMMAND ${PROJECT_SOURCE_DIR}/scripts/report_check.sh $<TARGET_FILE:nmc>
                   ${CMAKE_BINARY_DIR}/report_check)
  set_tests_properties(report.chromium PROPERTIES LABELS integration TIMEOUT 900)
endif()

if(NMC_BUILD_TESTS)
  # The layers (docs/architecture.md): no file includes a module above its
  # own; train/ and eval/ never include each other.
  add_test(NAME layers COMMAND python3 ${PROJECT_SOURCE_DIR}/scripts/check_layers.py ${PROJECT_SOURCE_DIR})
  # Committed results come from an ancestor of HEAD, or their README says why
  # they are older than the code.
  add_test(NAME results.provenance COMMAND python3 ${PROJECT_SOURCE_DIR}/scripts/check_results.py ${PROJECT_SOURCE_DIR} $<TARGET_FILE:nmc>)
  set_tests_properties(layers results.provenance PROPERTIES LABELS unit)
  # The docs' settings tables are the field tables' (nmc settings docs).
  add_test(NAME docs.settings COMMAND $<TARGET_FILE:nmc> settings docs --dir ${PROJECT_SOURCE_DIR}/docs --check)
  set_tests_properties(docs.settings PROPERTIES LABELS unit)
  # The refactoring guard: the tiny pipeline from a fixed seed gives the
  # committed record's checkpoints and results (about 2 minutes).
  add_test(NAME pipeline.regression COMMAND ${PROJECT_SOURCE_DIR}/scripts/pipeline_regression.sh)
  set_tests_properties(pipeline.regression PROPERTIES LABELS integration TIMEOUT 900
                       ENVIRONMENT "NMC=$<TARGET_FILE:nmc>;NMC_REGRESSION_DIR=${CMAKE_BINARY_DIR}/pipeline_regression"
                       FIXTURES_SETUP tiny_study COST 1000)
  # scripts/beyond.sh's declarative list on the tiny study the guard leaves
  # (short budgets, about 3 minutes).
  add_test(NAME study.beyond COMMAND ${PROJECT_SOURCE_DIR}/scripts/beyond_test.sh $<TARGET_FILE:nmc>
           ${CMAKE_BINARY_DIR}/pipeline_regression/tiny)
  # The two run one after the other, so a clean build's ctest (which has no
  # timings yet) starts them first (COST) rather than last.
  set_tests_properties(study.beyond PROPERTIES LABELS integration TIMEOUT 900 FIXTURES_REQUIRED tiny_study
                       ENVIRONMENT "BEYOND_WORK=${CMAKE_BINARY_DIR}/beyond_test" COST 900)
endif()

if(NMC_BUILD_TESTS)
  # Groups of ranks on loopback (docs/distributed.md): 2-rank BC equals one
  # process, sharded evaluation equals one process, a killed rank is named
  # within 60 s and the relaunch resumes.
  add_test(NAME dist.loopback COMMAND ${PROJECT_SOURCE_DIR}/scripts/dist_test.sh $<TARGET_FILE:nmc>)
  set_tests_properties(dist.loopback PROPERTIES LABELS integration TIMEOUT 900
                       ENVIRONMENT "DIST_WORK=${CMAKE_BINARY_DIR}/dist_test")
endif()
