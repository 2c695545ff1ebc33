// The nmc._core extension: the LibTorch-free libraries (simulator,
// renderer, dataset, expert, task environments). Errors: see
// RegisterErrors (ValueError for bad input, RuntimeError otherwise).
#include "python/bindings/common.h"

PYBIND11_MODULE(_core, m) {
  m.doc() = "NMC's simulator, renderer, EQA dataset, expert and task environments";
  nmc::python::RegisterErrors();
  nmc::python::BindSim(m);
  nmc::python::BindRender(m);
  nmc::python::BindEqa(m);
  nmc::python::BindExpert(m);
  nmc::python::BindTask(m);
  nmc::python::BindBench(m);
}
