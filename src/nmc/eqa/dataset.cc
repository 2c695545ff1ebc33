#include "nmc/eqa/dataset.h"

#include <cstring>
#include <filesystem>

#include "nmc/core/binary_io.h"
#include "nmc/core/check.h"
#include "nmc/core/file_io.h"
#include "nmc/sim/house_io.h"

namespace nmc::eqa {

const char* SplitName(Split s) {
  switch (s) {
    case Split::kTrain: return "train";
    case Split::kVal: return "val";
    case Split::kTest: return "test";
  }
  return "?";
}

bool ParseSplit(const std::string& name, Split* s) {
  for (Split c : {Split::kTrain, Split::kVal, Split::kTest})
    if (name == SplitName(c)) {
      *s = c;
      return true;
    }
  return false;
}

DatasetConfig PresetConfig(const std::string& name) {
  DatasetConfig c;
  c.preset = name;
  if (name == "tiny") {
    c.train_houses = 8;
    c.val_houses = 2;
    c.test_houses = 2;
    c.max_questions_per_house = 4;
    c.min_houses = 2;
    c.min_entropy = 0.3;
  } else if (name == "small") {
    c.train_houses = 48;
    c.val_houses = 6;
    c.test_houses = 6;
  } else if (name == "paper") {
    c.train_houses = 648;
    c.val_houses = 68;
    c.test_houses = 58;
    c.max_questions_per_house = 13;
  } else {
    ThrowInputError("--preset", "", "unknown preset '" + name +
                                        "' (expected tiny, small or paper)");
  }
  return c;
}

namespace {


Json PoseToJson(const sim::Pose& p) { return Json{p.x, p.z, p.heading}; }

sim::Pose PoseFromJson(const JsonReader& r, int num_headings) {
  if (r.ArraySize() != 3) r.Fail("expected [x, z, heading]");
  sim::Pose p{r.At(0).GetDouble(), r.At(1).GetDouble(),
              r.At(2).GetInt32()};
  if (p.heading < 0 || p.heading >= num_headings)
    r.At(2).Fail("heading out of range");
  return p;
}

// A pose of `house` (within its bounds, NaN refused).
sim::Pose PoseInHouse(const JsonReader& r, int num_headings, const sim::House& house) {
  const sim::Pose p = PoseFromJson(r, num_headings);
  const sim::Rect b = house.Bounds();
  if (!(p.x >= b.x0 && p.x <= b.x1 && p.z >= b.z0 && p.z <= b.z1))
    r.Fail("is outside the house '" + house.name + "'");
  return p;
}

void CheckHeader(const JsonReader& r, const std::string& format) {
  if (!r.json().is_object()) r.Fail("expected a JSON object");
  if (r.String("format") != format)
    r.Field("format").Fail("expected \"" + format + "\"");
  if (r.Int("version") != kDatasetFormatVersion)
    r.Field("version").Fail("unsupported version (this build reads " +
                            std::to_string(kDatasetFormatVersion) +
                            "; rebuild the dataset with nmc data build)");
}

Json Header(const std::string& format) {
  return {{"format", format}, {"version", kDatasetFormatVersion}};
}

// --- paths.bin ------------------------------------------------------------
constexpr char kMagic[8] = {'N', 'M', 'C', 'P', 'A', 'T', 'H', 'S'};

}  // namespace

const FieldTable<DatasetConfig>& DatasetConfigFields() {
  using C = DatasetConfig;
  static const FieldTable<C> t =
      FieldTable<C>("DatasetConfig", "dataset setting")
          .String("preset", &C::preset, {"tiny", "small", "paper"},
                  "the preset the other fields start from")
          .Seed("first_seed", &C::first_seed, "house i has generator seed first_seed + i")
          .Int("train_houses", &C::train_houses, 1, 100000, "houses in the train split")
          .Int("val_houses", &C::val_houses, 1, 100000, "houses in the val split")
          .Int("test_houses", &C::test_houses, 1, 100000, "houses in the test split")
          .Int("max_questions_per_house", &C::max_questions_per_house, 1, 10000,
               "questions kept per house after the entropy filter")
          .Real("min_entropy", &C::min_entropy, Range::Any(), "EQA's entropy filter")
          .Int("min_houses", &C::min_houses, 1, 100000,
               "a question's answer must vary over this many houses")
          .Int("max_preposition_share_pct", &C::max_preposition_share_pct, 0, 100,
               "cap on preposition questions, as in EQA's few percent")
          .Section("generator", &C::generator, sim::GeneratorConfigFields(), "the house generator")
          .Section("agent", &C::agent, sim::AgentConfigFields(), "the agent and its camera")
          .Section("target", &C::target, expert::TargetConfigFields(), "target poses and spawns")
          .Section("planner", &C::planner, expert::PlannerConfigFields(), "the expert's A*")
          .Int("num_threads", &C::num_threads, 0, 256, "build threads; 0: every core");
  return t;
}

Json DatasetConfigToJson(const DatasetConfig& c) { return DatasetConfigFields().ToJson(c); }

// The fields present in `r` read over the preset it names (small if none).
DatasetConfig DatasetConfigFromJson(const JsonReader& r) {
  if (!r.json().is_object()) r.Fail("expected an object of dataset settings");
  const std::string preset = r.Has("preset") ? r.String("preset") : "small";
  return DatasetConfigFields().FromJson(r, PresetConfig(preset));
}

const sim::House& Dataset::HouseOf(const Question& q) const {
  for (const sim::House& h : houses)
    if (h.name == q.house) return h;
  NMC_CHECK_MSG(false, "question " << q.id << " names unknown house " << q.house);
  return houses.front();
}

std::string EncodePaths(const std::vector<QuestionRecord>& records) {
  std::string out(kMagic, sizeof kMagic);
  AppendPod<uint32_t>(&out, kDatasetFormatVersion);
  AppendPod<uint32_t>(&out, static_cast<uint32_t>(records.size()));
  for (const QuestionRecord& r : records) {
    AppendPod<int32_t>(&out, r.question.id);
    AppendPod<uint32_t>(&out, static_cast<uint32_t>(r.path.poses.size()));
    for (size_t i = 0; i < r.path.poses.size(); ++i) {
      AppendPod<double>(&out, r.path.poses[i].x);
      AppendPod<double>(&out, r.path.poses[i].z);
      AppendPod<int16_t>(&out, static_cast<int16_t>(r.path.poses[i].heading));
      AppendPod<uint8_t>(&out, static_cast<uint8_t>(r.path.actions[i]));
    }
  }
  AppendPod<uint64_t>(&out, Fnv1a64(out.data(), out.size()));
  return out;
}

void DecodePaths(const std::string& bytes, const std::string& source,
                 std::vector<QuestionRecord>* records) {
  if (bytes.size() < sizeof kMagic + 16 ||
      std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0)
    ThrowInputError(source, "magic", "not an nmc paths file");
  const size_t body = bytes.size() - 8;
  uint64_t stored;
  std::memcpy(&stored, bytes.data() + body, 8);
  if (stored != Fnv1a64(bytes.data(), body))
    ThrowInputError(source, "checksum", "the file is damaged (checksum mismatch)");
  ByteReader in(bytes, body, source);
  in.Skip(sizeof kMagic, "magic");
  const uint32_t version = in.Get<uint32_t>("version");
  if (version != kDatasetFormatVersion)
    ThrowInputError(source, "version", "unsupported version " + std::to_string(version));
  const uint32_t count = in.Get<uint32_t>("count");
  if (count != records->size())
    ThrowInputError(source, "count", "holds " + std::to_string(count) +
                                         " paths but questions.json has " +
                                         std::to_string(records->size()));
  for (uint32_t k = 0; k < count; ++k) {
    QuestionRecord& r = (*records)[k];
    const int32_t id = in.Get<int32_t>("question id");
    if (id != r.question.id)
      ThrowInputError(source, "paths[" + std::to_string(k) + "].id",
                      "expected question " + std::to_string(r.question.id));
    const uint32_t n = in.Get<uint32_t>("length");
    if (n == 0 || n > 100000)
      ThrowInputError(source, "paths[" + std::to_string(k) + "].length", "implausible path length");
    r.path.poses.resize(n);
    r.path.actions.resize(n);
    for (uint32_t i = 0; i < n; ++i) {
      r.path.poses[i].x = in.Get<double>("x");
      r.path.poses[i].z = in.Get<double>("z");
      r.path.poses[i].heading = in.Get<int16_t>("heading");
      r.path.actions[i] = in.Get<uint8_t>("action");
      if (r.path.actions[i] > 3)
        ThrowInputError(source, "paths[" + std::to_string(k) + "].actions", "unknown action");
    }
  }
  if (in.pos() != body) ThrowInputError(source, "", "trailing bytes after the last path");
}

void SaveDataset(const std::string& dir, const Dataset& d) {
  MakeDirs(dir + "/houses");
  // dataset.json marks a finished dataset: take an old one away first, so
  // that a crash while overwriting never leaves old and new files mixed
  // under a valid marker.
  std::error_code ec;
  std::filesystem::remove(dir + "/dataset.json", ec);
  Json meta = Header("nmc-eqa-dataset");
  meta["config"] = DatasetConfigToJson(d.config);
  Json splits = {{"train", Json::array()}, {"val", Json::array()}, {"test", Json::array()}};
  for (const sim::House& h : d.houses) {
    splits[SplitName(d.split_of.at(h.name))].push_back(h.name);
  }
  meta["splits"] = splits;
  Json vocab = Header("nmc-eqa-vocab");
  vocab["question_tokens"] = d.vocab.ToJson();
  vocab["answers"] = d.answers.ToJson();
  Json by_house = Json::object();
  Json plans = Json::object();
  for (const QuestionRecord& r : d.questions) {
    const Question& q = r.question;
    Json spawns = Json::object();
    for (const SpawnPoint& s : r.spawns)
      spawns["T-" + std::to_string(s.k)] = {
          {"index", s.index}, {"pose", PoseToJson(s.pose)}, {"d0_m", s.d0_m}};
    by_house[q.house].push_back({{"id", q.id},
                                 {"type", QuestionTypeName(q.type)},
                                 {"question", q.text},
                                 {"answer", q.answer},
                                 {"target_object", q.target_object},
                                 {"target_room", q.target_room},
                                 {"target_pose", PoseToJson(r.target.pose)},
                                 {"target_coverage", r.target.coverage},
                                 {"path_length", r.path.size()},
                                 {"spawns", spawns}});
    Json steps = Json::array();
    for (const expert::PlanStep& s : r.plan.steps)
      steps.push_back({{"subgoal", expert::SubgoalName(s.subgoal)},
                       {"start", s.start},
                       {"end", s.end}});
    plans[std::to_string(q.id)] = steps;
  }
  Json questions = Header("nmc-eqa-questions");
  questions["houses"] = by_house;
  Json plan_file = Header("nmc-eqa-plans");
  plan_file["plans"] = plans;
  Json checksums = Json::object();
  auto write = [&](const std::string& name, const std::string& bytes) {
    WriteFileAtomic(dir + "/" + name, bytes);
    checksums[name] = HexChecksum(bytes);
  };
  write("paths.bin", EncodePaths(d.questions));
  write("plans.json", plan_file.dump(1) + "\n");
  write("questions.json", questions.dump(1) + "\n");
  write("vocab.json", vocab.dump(1) + "\n");
  // As sim::SaveHouse writes them (SaveJsonFile's layout), checksummed as written.
  for (const sim::House& h : d.houses)
    write("houses/" + h.name + ".json", sim::HouseToJson(h).dump(1) + "\n");
  // Every other file's checksum, so that a changed digit in questions.json
  // is caught on load, not used.
  meta["checksums"] = checksums;
  // Written last: a directory without it is an unfinished build.
  SaveJsonFile(dir + "/dataset.json", meta);
}

namespace {

// The file `name` of dataset `dir`, checked against dataset.json's record
// (datasets written before checksums were recorded have none).
std::string ReadChecked(const std::string& dir, const std::string& name, const Json& checksums) {
  const std::string path = dir + "/" + name;
  std::string bytes = ReadFile(path);
  if (checksums.is_object() && checksums.contains(name) &&
      checksums[name] != HexChecksum(bytes))
    ThrowInputError(path, "checksum",
                    "does not match the one dataset.json records: the file was changed or "
                    "damaged after the build");
  return bytes;
}

}  // namespace

Dataset LoadDataset(const std::string& dir) {
  Dataset d;
  const std::string meta_path = dir + "/dataset.json";
  if (!std::filesystem::exists(meta_path))
    ThrowInputError(dir, "", "not a dataset directory (no dataset.json)");
  const std::string meta_bytes = ReadFile(meta_path);
  const Json meta = ParseJson(meta_bytes, meta_path);
  d.checksum = HexChecksum(meta_bytes);
  const JsonReader mr(meta, meta_path);
  CheckHeader(mr, "nmc-eqa-dataset");
  d.config = DatasetConfigFromJson(mr.Field("config"));
  const Json checksums = mr.Has("checksums") ? mr.Field("checksums").json() : Json();
  const Split order[3] = {Split::kTrain, Split::kVal, Split::kTest};
  for (Split s : order) {
    const JsonReader names = mr.Field("splits").Field(SplitName(s));
    for (size_t i = 0; i < names.ArraySize(); ++i) {
      const std::string name = names.At(i).GetString();
      if (d.split_of.count(name))
        names.At(i).Fail("house '" + name + "' is in two splits");
      d.split_of[name] = s;
      const std::string house_file = "houses/" + name + ".json";
      d.houses.push_back(sim::HouseFromJson(
          ParseJson(ReadChecked(dir, house_file, checksums), dir + "/" + house_file),
          dir + "/" + house_file));
      if (d.houses.back().name != name)
        names.At(i).Fail("house file names another house");
    }
  }
  const std::string vocab_path = dir + "/vocab.json";
  const Json vj = ParseJson(ReadChecked(dir, "vocab.json", checksums), vocab_path);
  const JsonReader vr(vj, vocab_path);
  CheckHeader(vr, "nmc-eqa-vocab");
  d.vocab = Vocabulary::FromJson(vr.Field("question_tokens"));
  d.answers = AnswerSet::FromJson(vr.Field("answers"));

  const std::string q_path = dir + "/questions.json";
  const Json qj = ParseJson(ReadChecked(dir, "questions.json", checksums), q_path);
  const JsonReader qr(qj, q_path);
  CheckHeader(qr, "nmc-eqa-questions");
  const JsonReader houses = qr.Field("houses");
  if (!houses.json().is_object()) houses.Fail("expected an object of houses");
  std::map<std::string, const sim::House*> by_name;
  for (const sim::House& h : d.houses) by_name[h.name] = &h;
  const int nh = d.config.agent.num_headings;
  for (auto it = houses.json().begin(); it != houses.json().end(); ++it) {
    if (!by_name.count(it.key()))
      houses.Field(it.key()).Fail("house is in no split");
    const sim::House& house = *by_name[it.key()];
    const JsonReader list = houses.Field(it.key());
    for (size_t i = 0; i < list.ArraySize(); ++i) {
      const JsonReader e = list.At(i);
      QuestionRecord r;
      Question& q = r.question;
      q.id = e.Int32("id");
      q.house = it.key();
      if (!ParseQuestionType(e.String("type"), &q.type))
        e.Field("type").Fail("unknown question type");
      q.text = e.String("question");
      q.answer = e.String("answer");
      if (d.answers.Id(q.answer) < 0) e.Field("answer").Fail("not in vocab.json's answers");
      q.target_object = e.Int32("target_object");
      if (q.target_object < 0 || q.target_object >= static_cast<int>(house.objects.size()))
        e.Field("target_object").Fail("no such object in the house");
      q.target_room = e.Int32("target_room");
      if (q.target_room != house.objects[q.target_object].room)
        e.Field("target_room").Fail("is not the target object's room");
      r.target.pose = PoseInHouse(e.Field("target_pose"), nh, house);
      r.target.coverage = e.Double("target_coverage");
      for (int k : kSpawnKs) {
        const JsonReader s = e.Field("spawns").Field("T-" + std::to_string(k));
        r.spawns.push_back({k, s.Int32("index"),
                            PoseInHouse(s.Field("pose"), nh, house), s.Double("d0_m")});
      }
      d.questions.push_back(std::move(r));
    }
  }
  std::sort(d.questions.begin(), d.questions.end(),
            [](const QuestionRecord& a, const QuestionRecord& b) {
              return a.question.id < b.question.id;
            });
  for (size_t i = 1; i < d.questions.size(); ++i)
    if (d.questions[i].question.id == d.questions[i - 1].question.id)
      ThrowInputError(q_path, "id", "question id " + std::to_string(d.questions[i].question.id) +
                                        " appears twice");

  const std::string p_path = dir + "/plans.json";
  const Json pj = ParseJson(ReadChecked(dir, "plans.json", checksums), p_path);
  const JsonReader pr(pj, p_path);
  CheckHeader(pr, "nmc-eqa-plans");
  for (QuestionRecord& r : d.questions) {
    const JsonReader steps = pr.Field("plans").Field(std::to_string(r.question.id));
    for (size_t i = 0; i < steps.ArraySize(); ++i) {
      const JsonReader s = steps.At(i);
      expert::PlanStep st;
      st.subgoal = expert::ParseSubgoal(s.String("subgoal"));
      if (st.subgoal < 0) s.Field("subgoal").Fail("unknown subgoal");
      st.start = s.Int32("start");
      st.end = s.Int32("end");
      r.plan.steps.push_back(st);
    }
  }
  const std::string paths_path = dir + "/paths.bin";
  DecodePaths(ReadChecked(dir, "paths.bin", checksums), paths_path, &d.questions);
  // Cross-file consistency: spans and spawns index into the paths.
  for (const QuestionRecord& r : d.questions) {
    const int n = r.path.size();
    const std::string f = "plans." + std::to_string(r.question.id);
    for (const expert::PlanStep& s : r.plan.steps)
      if (s.start < 0 || s.end < s.start || s.end >= n)
        ThrowInputError(p_path, f, "span outside the expert path of " + std::to_string(n) + " poses");
    for (const SpawnPoint& s : r.spawns)
      if (s.index < 0 || s.index >= n || !(r.path.poses[s.index] == s.pose))
        ThrowInputError(q_path, "question " + std::to_string(r.question.id) + ".spawns",
                        "spawn does not lie on the expert path");
  }
  return d;
}

}  // namespace nmc::eqa
