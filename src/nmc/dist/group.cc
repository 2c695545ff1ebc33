#include "nmc/dist/group.h"

#include <torch/csrc/distributed/c10d/ProcessGroupGloo.hpp>
#include <torch/csrc/distributed/c10d/TCPStore.hpp>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include "nmc/core/check.h"

namespace nmc::dist {

namespace {

using Ms = std::chrono::milliseconds;

constexpr int64_t kBucketElements = 1 << 20;  // 4 MB of floats
constexpr Ms kBeatEvery{1000};
constexpr Ms kBeatWatch{2500};  // a rank whose heartbeat did not move in this long stopped answering

std::vector<uint8_t> Bytes(const std::string& s) { return {s.begin(), s.end()}; }

std::string BeatKey(int r) { return "nmc/beat/" + std::to_string(r); }
std::string AgreeKey(int r) { return "nmc/agree/" + std::to_string(r); }

// agreement as "field\tvalue" lines (fields hold no tab or newline: they
// are flags and setting names), and back.
std::string EncodeAgreement(const std::map<std::string, std::string>& a) {
  std::string s;
  for (const auto& [k, v] : a) s += k + "\t" + v + "\n";
  return s;
}
std::map<std::string, std::string> DecodeAgreement(const std::string& s) {
  std::map<std::string, std::string> a;
  std::istringstream in(s);
  std::string line;
  while (std::getline(in, line)) {
    const size_t tab = line.find('\t');
    if (tab != std::string::npos) a[line.substr(0, tab)] = line.substr(tab + 1);
  }
  return a;
}

// Throws InputError naming the first field where rank `other`'s agreement
// differs from this rank's.
void CheckAgreement(const DistConfig& c, int other, const std::map<std::string, std::string>& theirs) {
  const auto& mine = c.agreement;
  auto value = [](const std::map<std::string, std::string>& m, const std::string& k) {
    const auto it = m.find(k);
    return it == m.end() ? std::string("(not given)") : "'" + it->second + "'";
  };
  std::set<std::string> fields;
  for (const auto& kv : mine) fields.insert(kv.first);
  for (const auto& kv : theirs) fields.insert(kv.first);
  for (const std::string& k : fields) {
    if (value(mine, k) == value(theirs, k)) continue;
    ThrowInputError("rank " + std::to_string(other) + " of " + std::to_string(c.world_size), k,
                    "is " + value(theirs, k) + " there and " + value(mine, k) + " on rank " +
                        std::to_string(c.rank) +
                        ": every rank must run the same command, settings and input files");
  }
}

}  // namespace

struct Group::Impl {
  DistConfig cfg;
  c10::intrusive_ptr<c10d::TCPStore> store;
  c10::intrusive_ptr<c10d::TCPStore> beat_store;  // the heartbeat thread's own connection
  c10::intrusive_ptr<c10d::ProcessGroupGloo> pg;
  std::thread beat;
  std::mutex mu;
  std::condition_variable cv;
  bool stop = false;
  bool failed = false;
  int64_t gathers = 0;

  c10::intrusive_ptr<c10d::TCPStore> Connect(bool server) const {
    c10d::TCPStoreOptions o;
    o.port = static_cast<uint16_t>(cfg.master_port);
    o.isServer = server;
    o.numWorkers = server ? c10::optional<size_t>(cfg.world_size) : c10::nullopt;
    o.waitWorkers = false;
    o.timeout = Ms(static_cast<int64_t>(cfg.timeout_s * 1000));
    return c10::make_intrusive<c10d::TCPStore>(cfg.master_addr, o);
  }

  // Every second: this rank's heartbeat, and a look at the others'. A peer
  // whose heartbeat has not moved for silent_s (frozen, or its host gone:
  // a dead process is seen at once by the collectives) stops this rank
  // with a message naming it; the files it writes are atomic, so nothing
  // is left half-written.
  void Beat() {
    using Clock = std::chrono::steady_clock;
    int64_t n = 0;
    const auto silent = std::chrono::milliseconds(static_cast<int64_t>(cfg.silent_s * 1000));
    std::vector<std::string> seen(cfg.world_size);
    std::vector<Clock::time_point> moved(cfg.world_size, Clock::now());
    std::unique_lock<std::mutex> lock(mu);
    while (!stop) {
      const auto now = Clock::now();
      try {
        beat_store->set(BeatKey(cfg.rank), Bytes(std::to_string(++n)));
        for (int r = 0; r < cfg.world_size; ++r) {
          if (r == cfg.rank) continue;
          const auto b = beat_store->get(BeatKey(r));
          std::string v(b.begin(), b.end());
          if (v == "done" || v != seen[r]) {
            seen[r] = std::move(v);
            moved[r] = now;
          }
        }
      } catch (const std::exception&) {
        // The store's host (rank 0) does not answer: it alone is blamed,
        // unless it said it was through.
        for (int r = 1; r < cfg.world_size; ++r) moved[r] = now;
        if (seen[0] == "done") moved[0] = now;
      }
      for (int r = 0; r < cfg.world_size; ++r)
        if (r != cfg.rank && now - moved[r] > silent) {
          const std::string store =
              r == 0 ? ", or its store at " + cfg.master_addr + ":" + std::to_string(cfg.master_port) + " is gone"
                     : "";
          std::fprintf(stderr,
                       "error: rank %d of %d: rank %d stopped answering (no heartbeat for %.0f s%s): "
                       "stopping\n",
                       cfg.rank, cfg.world_size, r, cfg.silent_s, store.c_str());
          std::fflush(stderr);
          std::_Exit(4);
        }
      cv.wait_for(lock, kBeatEvery, [this] { return stop; });
    }
  }

  // The ranks whose heartbeat did not move over kBeatWatch.
  std::string Silent() {
    std::vector<std::string> before(cfg.world_size), after(cfg.world_size);
    auto read = [&](std::vector<std::string>* v) {
      for (int r = 0; r < cfg.world_size; ++r) {
        if (r == cfg.rank) continue;
        const auto b = store->get(BeatKey(r));
        (*v)[r] = std::string(b.begin(), b.end());
      }
    };
    try {
      store->setTimeout(kBeatWatch);
      read(&before);
      std::this_thread::sleep_for(kBeatWatch);
      read(&after);
      store->setTimeout(Ms(static_cast<int64_t>(cfg.timeout_s * 1000)));
    } catch (const std::exception&) {
      return "rank 0 (the store's host, " + cfg.master_addr + ":" + std::to_string(cfg.master_port) + ")";
    }
    std::string s, finished;
    for (int r = 0; r < cfg.world_size; ++r) {
      if (r == cfg.rank || before[r] != after[r]) continue;
      std::string& to = after[r] == "done" ? finished : s;
      to += (to.empty() ? "rank " : ", rank ") + std::to_string(r);
    }
    if (!finished.empty()) s += (s.empty() ? "" : "; ") + finished + " had finished";
    return s.empty() ? "no rank (every heartbeat moves: a collective mismatch or a slow rank)" : s;
  }

  [[noreturn]] void Fail(const char* what, const std::string& why) {
    failed = true;
    std::ostringstream m;
    m << "rank " << cfg.rank << " of " << cfg.world_size << ": " << what << " failed (collective timeout "
      << cfg.timeout_s << " s); stopped answering: " << Silent() << " (" << why.substr(0, 300) << ")";
    throw DistError(m.str());
  }

  void Wait(const c10::intrusive_ptr<c10d::Work>& w, const char* what) {
    try {
      w->wait(Ms(static_cast<int64_t>(cfg.timeout_s * 1000)));
    } catch (const std::exception& e) {
      Fail(what, e.what());
    }
  }
};

Group::Group(const DistConfig& c) : impl_(std::make_unique<Impl>()) {
  CheckDistConfig(c, "the group's settings");
  Impl& g = *impl_;
  g.cfg = c;
  try {
    g.store = g.Connect(c.rank == 0);
    g.beat_store = g.Connect(false);
    g.beat_store->set(BeatKey(c.rank), Bytes("0"));
    // The heartbeat's reads must not wait out the collective timeout when
    // rank 0 freezes: a few beats at most.
    g.beat_store->setTimeout(3 * kBeatEvery);
    auto opts = c10d::ProcessGroupGloo::Options::create(Ms(static_cast<int64_t>(c.timeout_s * 1000)));
    if (!c.ifname.empty())
      opts->devices.push_back(c10d::ProcessGroupGloo::createDeviceForInterface(c.ifname));
    else if (c.master_addr == "127.0.0.1" || c.master_addr == "localhost")
      opts->devices.push_back(c10d::ProcessGroupGloo::createDeviceForHostname("127.0.0.1"));
    else
      opts->devices.push_back(c10d::ProcessGroupGloo::createDefaultDevice());
    opts->threads = 1;
    g.pg = c10::make_intrusive<c10d::ProcessGroupGloo>(g.store, c.rank, c.world_size, opts);
    g.store->set(AgreeKey(c.rank), Bytes(EncodeAgreement(c.agreement)));
  } catch (const std::exception& e) {
    throw DistError("rank " + std::to_string(c.rank) + " of " + std::to_string(c.world_size) +
                    ": could not join the group at " + c.master_addr + ":" +
                    std::to_string(c.master_port) + " within " + std::to_string(c.timeout_s) +
                    " s: " + std::string(e.what()).substr(0, 300));
  }
  g.beat = std::thread([&g] { g.Beat(); });
  try {
    // Through the store, before any collective: every rank compares every
    // other rank's agreement with its own, so each stops with the message.
    for (int r = 0; r < c.world_size; ++r) {
      if (r == c.rank) continue;
      std::vector<uint8_t> b;
      try {
        b = g.store->get(AgreeKey(r));
      } catch (const std::exception& e) {
        g.Fail("the settings check", e.what());
      }
      CheckAgreement(c, r, DecodeAgreement(std::string(b.begin(), b.end())));
    }
    Barrier();
  } catch (...) {
    {
      std::lock_guard<std::mutex> lock(g.mu);
      g.stop = true;
    }
    g.cv.notify_all();
    g.beat.join();
    throw;
  }
}

Group::~Group() {
  {
    std::lock_guard<std::mutex> lock(impl_->mu);
    impl_->stop = true;
  }
  impl_->cv.notify_all();
  if (impl_->beat.joinable()) impl_->beat.join();
  if (!impl_->failed) {
    try {  // a rank that is through is not silent to those still writing
      impl_->beat_store->set(BeatKey(impl_->cfg.rank), Bytes("done"));
    } catch (const std::exception&) {
    }
  }
}

int Group::rank() const { return impl_->cfg.rank; }
int Group::size() const { return impl_->cfg.world_size; }

void Group::Broadcast(std::vector<torch::Tensor> tensors, int root) {
  if (tensors.empty()) return;
  torch::NoGradGuard no_grad;
  std::vector<torch::Tensor> flat;
  for (const torch::Tensor& t : tensors) flat.push_back(t.detach().reshape({-1}).to(torch::kFloat64));
  std::vector<torch::Tensor> one = {torch::cat(flat)};
  c10d::BroadcastOptions o;
  o.rootRank = root;
  impl_->Wait(impl_->pg->broadcast(one, o), "broadcast");
  int64_t at = 0;
  for (torch::Tensor& t : tensors) {
    const int64_t n = t.numel();
    t.copy_(one[0].slice(0, at, at + n).view(t.sizes()).to(t.scalar_type()));
    at += n;
  }
}

void Group::BroadcastModule(torch::nn::Module& m) {
  std::vector<torch::Tensor> ts = m.parameters();
  for (const torch::Tensor& b : m.buffers())
    if (b.is_floating_point()) ts.push_back(b);
  Broadcast(ts);
}

void Group::AverageBuffers(torch::nn::Module& m) {
  torch::NoGradGuard no_grad;
  std::vector<torch::Tensor> bufs;
  for (const torch::Tensor& b : m.buffers())
    if (b.is_floating_point()) bufs.push_back(b);
  if (bufs.empty()) return;
  std::vector<torch::Tensor> flat;
  for (const torch::Tensor& b : bufs) flat.push_back(b.reshape({-1}));
  torch::Tensor one = torch::cat(flat);
  AllReduceSum(one);
  one.div_(size());
  int64_t at = 0;
  for (torch::Tensor& b : bufs) {
    const int64_t n = b.numel();
    b.copy_(one.slice(0, at, at + n).view(b.sizes()));
    at += n;
  }
}

uint64_t RankSeed(uint64_t seed, const Group* group) { return RankSeed(seed, group ? group->rank() : 0); }

void Group::AllReduceSum(torch::Tensor t) {
  std::vector<torch::Tensor> one = {t};
  impl_->Wait(impl_->pg->allreduce(one), "all-reduce");
}

std::vector<double> Group::SumDoubles(const std::vector<double>& x) {
  if (x.empty()) return x;
  torch::Tensor t = torch::tensor(x, torch::kFloat64);
  AllReduceSum(t);
  return std::vector<double>(t.data_ptr<double>(), t.data_ptr<double>() + t.numel());
}

std::vector<std::vector<double>> Group::AllGather(const std::vector<double>& x) {
  const int n = size();
  std::vector<double> lens(n, 0.0);
  lens[rank()] = static_cast<double>(x.size());
  lens = SumDoubles(lens);
  int64_t most = 0;
  for (double l : lens) most = std::max<int64_t>(most, static_cast<int64_t>(l));
  std::vector<double> all(static_cast<size_t>(n * most), 0.0);
  std::copy(x.begin(), x.end(), all.begin() + rank() * most);
  all = SumDoubles(all);  // each rank's slot is zero on the others
  std::vector<std::vector<double>> out(n);
  for (int r = 0; r < n; ++r)
    out[r].assign(all.begin() + r * most, all.begin() + r * most + static_cast<int64_t>(lens[r]));
  return out;
}

torch::Tensor Group::AllGatherRows(const torch::Tensor& mine) {
  torch::NoGradGuard no_grad;
  const int n = size();
  std::vector<double> rows(n, 0.0);
  rows[rank()] = static_cast<double>(mine.size(0));
  rows = SumDoubles(rows);
  int64_t most = 0;
  for (double r : rows) most = std::max<int64_t>(most, static_cast<int64_t>(r));
  std::vector<int64_t> shape = mine.sizes().vec();
  shape[0] = most;
  if (most == 0) return torch::zeros(shape, mine.options());  // nothing anywhere
  torch::Tensor padded = torch::zeros(shape, mine.options());
  if (mine.size(0) > 0) padded.slice(0, 0, mine.size(0)).copy_(mine);
  std::vector<torch::Tensor> outs;
  for (int r = 0; r < n; ++r) outs.push_back(torch::empty(shape, mine.options()));
  std::vector<std::vector<torch::Tensor>> out_lists = {outs};
  std::vector<torch::Tensor> in = {padded};
  impl_->Wait(impl_->pg->allgather(out_lists, in), "all-gather");
  std::vector<torch::Tensor> parts;
  for (int r = 0; r < n; ++r) parts.push_back(out_lists[0][r].slice(0, 0, static_cast<int64_t>(rows[r])));
  return torch::cat(parts);
}

void Group::AllReduceGradients(const std::vector<torch::Tensor>& params) {
  torch::NoGradGuard no_grad;
  std::vector<double> has(params.size(), 0.0);
  for (size_t i = 0; i < params.size(); ++i) has[i] = params[i].grad().defined() ? 1.0 : 0.0;
  has = SumDoubles(has);
  std::vector<torch::Tensor> bucket;
  int64_t elements = 0;
  auto flush = [&] {
    if (bucket.empty()) return;
    std::vector<torch::Tensor> flat;
    for (const torch::Tensor& g : bucket) flat.push_back(g.reshape({-1}));
    std::vector<torch::Tensor> one = {torch::cat(flat)};
    impl_->Wait(impl_->pg->allreduce(one), "gradient all-reduce");
    int64_t at = 0;
    for (torch::Tensor& g : bucket) {
      const int64_t n = g.numel();
      g.copy_(one[0].slice(0, at, at + n).view(g.sizes()));
      at += n;
    }
    bucket.clear();
    elements = 0;
  };
  for (size_t i = 0; i < params.size(); ++i) {
    if (has[i] == 0) continue;  // no rank has one: it stays undefined
    torch::Tensor p = params[i];
    if (!p.grad().defined()) p.mutable_grad() = torch::zeros_like(p);
    bucket.push_back(p.grad());
    elements += p.numel();
    if (elements >= kBucketElements) flush();
  }
  flush();
}

std::vector<std::string> Group::GatherToMain(const std::string& bytes) {
  Impl& g = *impl_;
  const std::string prefix = "nmc/gather/" + std::to_string(g.gathers++) + "/";
  try {
    g.store->set(prefix + std::to_string(rank()), Bytes(bytes));
  } catch (const std::exception& e) {
    g.Fail("gather", e.what());
  }
  Barrier();  // every rank's bytes are in the store
  std::vector<std::string> out;
  if (main()) {
    try {
      for (int r = 0; r < size(); ++r) {
        const auto b = g.store->get(prefix + std::to_string(r));
        out.emplace_back(b.begin(), b.end());
        g.store->deleteKey(prefix + std::to_string(r));
      }
    } catch (const std::exception& e) {
      g.Fail("gather", e.what());
    }
  }
  Barrier();  // rank 0 has read them before anyone goes on
  return out;
}

void Group::Barrier() { impl_->Wait(impl_->pg->barrier(), "barrier"); }

}  // namespace nmc::dist
