# The nmc Python module: pybind11 bindings over the libraries, one file per
# module (like habitat-sim's src/esp/bindings); nothing in src/ includes
# them. Two extensions: nmc._core (LibTorch-free, so `import nmc` is fast)
# and nmc._agents (the trained agents, LibTorch), imported by nmc.agents
# only. The package is assembled in <build>/python/nmc:
#   PYTHONPATH=build/release/python /usr/bin/python3 -c "import nmc"

# Debian's interpreter, the one python3-numpy and python3-pytest are for
# (a pyenv or venv python3 earlier on PATH would lack them).
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(Python REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG REQUIRED)

set(NMC_PY_PACKAGE ${CMAKE_BINARY_DIR}/python/nmc)

pybind11_add_module(nmc_py_core MODULE
  bindings/module.cc bindings/sim_bindings.cc bindings/render_bindings.cc
  bindings/eqa_bindings.cc bindings/expert_bindings.cc bindings/task_bindings.cc
  bindings/bench_bindings.cc)
target_link_libraries(nmc_py_core PRIVATE nmc::lib)
target_include_directories(nmc_py_core PRIVATE ${PROJECT_SOURCE_DIR})
set_target_properties(nmc_py_core PROPERTIES OUTPUT_NAME _core
                      LIBRARY_OUTPUT_DIRECTORY ${NMC_PY_PACKAGE})

pybind11_add_module(nmc_py_agents MODULE bindings/agents_module.cc)
target_link_libraries(nmc_py_agents PRIVATE nmc::nn)
target_include_directories(nmc_py_agents PRIVATE ${PROJECT_SOURCE_DIR})
set_target_properties(nmc_py_agents PROPERTIES OUTPUT_NAME _agents
                      LIBRARY_OUTPUT_DIRECTORY ${NMC_PY_PACKAGE})

# The pure-Python half of the package, copied next to the extensions.
file(GLOB NMC_PY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/nmc/*.py)
set(NMC_PY_COPIES)
foreach(f ${NMC_PY_SOURCES})
  get_filename_component(name ${f} NAME)
  add_custom_command(OUTPUT ${NMC_PY_PACKAGE}/${name}
                     COMMAND ${CMAKE_COMMAND} -E copy_if_different ${f} ${NMC_PY_PACKAGE}/${name}
                     DEPENDS ${f})
  list(APPEND NMC_PY_COPIES ${NMC_PY_PACKAGE}/${name})
endforeach()
add_custom_target(nmc_py_package ALL DEPENDS ${NMC_PY_COPIES})
add_dependencies(nmc_py_core nmc_py_package)

# Installed as Debian's python3 looks for packages (override for a venv).
set(NMC_PYTHON_INSTALL_DIR "${CMAKE_INSTALL_LIBDIR}/python3/dist-packages" CACHE STRING
    "where cmake --install puts the nmc Python package, relative to the prefix")
install(TARGETS nmc_py_core nmc_py_agents LIBRARY DESTINATION ${NMC_PYTHON_INSTALL_DIR}/nmc)
install(FILES ${NMC_PY_SOURCES} DESTINATION ${NMC_PYTHON_INSTALL_DIR}/nmc)

if(NMC_BUILD_TESTS)
  # pytest over python/tests with the built package first on the path; it
  # builds a tiny dataset and models of its own (see tests/conftest.py).
  add_test(NAME python.pytest
           COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(python.pytest PROPERTIES
    LABELS unit
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;NMC_BIN=$<TARGET_FILE:nmc>;OMP_WAIT_POLICY=PASSIVE;PYTHONDONTWRITEBYTECODE=1")
endif()
