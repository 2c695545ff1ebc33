// Deterministic random numbers that give the same stream on every platform
// and standard library (std::uniform_*_distribution does not promise that).
#ifndef NMC_CORE_RNG_H_
#define NMC_CORE_RNG_H_

#include <cstdint>
#include <vector>

namespace nmc {

// SplitMix64 step: a good 64-bit mixer, used to seed and to derive sub-seeds.
uint64_t SplitMix64(uint64_t* state);

// Returns a seed derived from `seed` and a stream label, so that independent
// parts of a computation (house 17's objects, say) get independent streams.
uint64_t DeriveSeed(uint64_t seed, uint64_t stream);

// xoshiro256** generator with a few portable distributions.
class Rng {
 public:
  explicit Rng(uint64_t seed);

  // Next raw 64 random bits.
  uint64_t Next();
  // Uniform in [0, 1).
  double Uniform();
  // Uniform in [lo, hi).
  double Uniform(double lo, double hi);
  // Uniform integer in [lo, hi] (inclusive). Requires lo <= hi.
  int UniformInt(int lo, int hi);
  // True with probability p.
  bool Bernoulli(double p);
  // Standard normal (Box-Muller), deterministic.
  double Normal();
  // Index drawn with probability proportional to weights (all >= 0, sum > 0).
  int Categorical(const std::vector<double>& weights);
  // The generator's state, to save a stream and go on with it later
  // (resumable n-step rollouts): Rng(1).SetState(r.State()) then draws what
  // r would.
  std::vector<uint64_t> State() const { return {s_[0], s_[1], s_[2], s_[3]}; }
  // Requires state.size() == 4 (as State() returns).
  void SetState(const std::vector<uint64_t>& state);
  // Fisher-Yates shuffle of v.
  template <typename T>
  void Shuffle(std::vector<T>* v) {
    for (int i = static_cast<int>(v->size()) - 1; i > 0; --i) {
      int j = UniformInt(0, i);
      std::swap((*v)[i], (*v)[j]);
    }
  }

 private:
  uint64_t s_[4];
};

}  // namespace nmc

#endif  // NMC_CORE_RNG_H_
