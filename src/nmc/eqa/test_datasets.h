// Dataset configs for tests.
#ifndef NMC_EQA_TEST_DATASETS_H_
#define NMC_EQA_TEST_DATASETS_H_

#include "nmc/eqa/dataset.h"

namespace nmc::eqa::testing {

// The tiny preset cut to 3 / 1 / 1 houses with at most 3 questions each:
// every split present, built in a few seconds on both cores.
inline DatasetConfig SmallestConfig() {
  DatasetConfig c = PresetConfig("tiny");
  c.train_houses = 3;
  c.val_houses = 1;
  c.test_houses = 1;
  c.max_questions_per_house = 3;
  c.num_threads = 2;
  return c;
}

}  // namespace nmc::eqa::testing

#endif  // NMC_EQA_TEST_DATASETS_H_
