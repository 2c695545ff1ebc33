// nmc.Dataset (an EQA dataset directory) and nmc.Vocabulary.
#include <memory>

#include "nmc/core/file_io.h"
#include "nmc/eqa/build.h"
#include "nmc/eqa/dataset.h"
#include "nmc/eqa/questions.h"
#include "nmc/eqa/vocab.h"
#include "nmc/expert/lifting.h"
#include "python/bindings/common.h"

namespace nmc::python {

namespace {

using DatasetPtr = std::shared_ptr<eqa::Dataset>;  // pybind11 holders are non-const

eqa::Split SplitArg(const std::string& name) {
  eqa::Split s;
  if (!eqa::ParseSplit(name, &s)) ThrowInputError("split", name, "expected train, val or test");
  return s;
}

py::dict QuestionDict(const eqa::Dataset& d, const eqa::QuestionRecord& r) {
  py::dict q;
  q["id"] = r.question.id;
  q["house"] = r.question.house;
  q["split"] = eqa::SplitName(d.SplitOf(r.question));
  q["type"] = eqa::QuestionTypeName(r.question.type);
  q["text"] = r.question.text;
  q["answer"] = r.question.answer;
  q["answer_index"] = d.answers.Id(r.question.answer);
  q["target_object"] = r.question.target_object;
  q["target_room"] = r.question.target_room;
  q["target_pose"] = r.target.pose;
  q["path_length"] = r.path.size();
  py::list spawns;
  for (const eqa::SpawnPoint& s : r.spawns) {
    py::dict sp;
    sp["k"] = s.k;
    sp["index"] = s.index;
    sp["pose"] = s.pose;
    sp["d0_m"] = s.d0_m;
    spawns.append(sp);
  }
  q["spawns"] = spawns;
  py::list plan;
  for (const expert::PlanStep& st : r.plan.steps) {
    py::dict p;
    p["subgoal"] = expert::SubgoalName(st.subgoal);
    p["subgoal_id"] = st.subgoal;
    p["start"] = st.start;
    p["end"] = st.end;
    plan.append(p);
  }
  q["plan"] = plan;
  return q;
}

const eqa::QuestionRecord& Record(const eqa::Dataset& d, int id) {
  for (const eqa::QuestionRecord& r : d.questions)
    if (r.question.id == id) return r;
  ThrowInputError("question_id", std::to_string(id), "no such question in the dataset");
}

}  // namespace

void BindEqa(py::module_& m) {
  py::class_<eqa::Vocabulary>(m, "Vocabulary",
                              "Question tokens: <NULL> 0, <START> 1, <END> 2, <UNK> 3, then words.")
      .def("__len__", &eqa::Vocabulary::size)
      .def("token", [](const eqa::Vocabulary& v, int i) {
        if (i < 0 || i >= v.size()) ThrowInputError("token", std::to_string(i), "out of range");
        return v.Token(i);
      }, py::arg("index"))
      .def("id", &eqa::Vocabulary::Id, py::arg("token"), "The token's id, or 3 (<UNK>).")
      .def("encode", [](const eqa::Vocabulary& v, const std::string& text) {
        std::vector<std::string> unknown;
        const std::vector<int> ids = v.Encode(text, &unknown);
        return py::make_tuple(py::array_t<int32_t>(ids.size(), ids.data()), unknown);
      }, py::arg("text"),
         "(token ids as an int32 array <START> ... <END>, the words outside the vocabulary "
         "that became <UNK>).");

  py::class_<eqa::Dataset, DatasetPtr>(
      m, "Dataset", "An EQA dataset: houses in splits, questions, spawns, plans, expert paths.")
      .def_static("load", [](py::handle path) {
        const std::string dir = PathArg(path, "dir");
        py::gil_scoped_release release;
        return std::make_shared<eqa::Dataset>(eqa::LoadDataset(dir));
      }, py::arg("dir"), "Loads and validates a dataset directory (`nmc data build`'s output).")
      .def_static("build", [](py::handle path, const std::string& preset, py::handle config,
                              bool progress) {
        const std::string dir = PathArg(path, "dir");
        CheckWritableDir(dir, "dir");  // before the build, not after it
        Json j = ToJson(config, "config");
        if (!j.is_object()) ThrowInputError("config", j.dump(), "expected a dict of settings");
        j["preset"] = preset;
        const eqa::DatasetConfig c = eqa::DatasetConfigFromJson(JsonReader(j, "config"));
        py::gil_scoped_release release;
        eqa::Dataset d = eqa::BuildDataset(c, progress);
        eqa::SaveDataset(dir, d);
        return std::make_shared<eqa::Dataset>(std::move(d));
      }, py::arg("dir"), py::arg("preset") = "tiny", py::arg("config") = py::none(),
         py::arg("progress") = false,
         "Builds a dataset (preset tiny, small or paper; `config` overrides settings, e.g. "
         "{'train_houses': 3}) and writes it to `dir`.")
      .def("__repr__", [](const eqa::Dataset& d) {
        int n[3] = {0, 0, 0};
        for (const sim::House& h : d.houses) ++n[static_cast<int>(d.split_of.at(h.name))];
        return "<nmc.Dataset: " + std::to_string(d.houses.size()) + " houses (train " +
               std::to_string(n[0]) + ", val " + std::to_string(n[1]) + ", test " +
               std::to_string(n[2]) + "), " + std::to_string(d.questions.size()) +
               " questions, " + std::to_string(d.vocab.size()) + " words, " +
               std::to_string(d.answers.size()) + " answers>";
      })
      .def_property_readonly("config", [](const eqa::Dataset& d) {
        return FromJson(eqa::DatasetConfigToJson(d.config));
      })
      .def_property_readonly("vocab", [](const eqa::Dataset& d) { return d.vocab; })
      .def_property_readonly("answers", [](const eqa::Dataset& d) {
        std::vector<std::string> a;
        for (int i = 0; i < d.answers.size(); ++i) a.push_back(d.answers.Answer(i));
        return a;
      })
      .def("houses", [](const eqa::Dataset& d, py::handle split) {
        std::vector<std::string> out;
        const bool all = split.is_none();
        const eqa::Split s = all ? eqa::Split::kTrain : SplitArg(split.cast<std::string>());
        for (const sim::House& h : d.houses)
          if (all || d.split_of.at(h.name) == s) out.push_back(h.name);
        return out;
      }, py::arg("split") = py::none(), "House names (of one split).")
      .def("house", [](const eqa::Dataset& d, const std::string& name) {
        for (const sim::House& h : d.houses)
          if (h.name == name) return h;
        ThrowInputError("house", name, "no such house in the dataset");
      }, py::arg("name"))
      .def("questions", [](const eqa::Dataset& d, py::handle split) {
        py::list out;
        const bool all = split.is_none();
        const eqa::Split s = all ? eqa::Split::kTrain : SplitArg(split.cast<std::string>());
        for (const eqa::QuestionRecord& r : d.questions)
          if (all || d.SplitOf(r.question) == s) out.append(QuestionDict(d, r));
        return out;
      }, py::arg("split") = py::none(),
         "Questions as dicts: id, house, split, type, text, answer, target, spawns (k, pose, "
         "d0_m), plan (subgoal, start, end), path_length.")
      .def("question", [](const eqa::Dataset& d, int id) { return QuestionDict(d, Record(d, id)); },
           py::arg("id"))
      .def("expert_path", [](const eqa::Dataset& d, int id) {
        return PathArrays(Record(d, id).path);
      }, py::arg("id"),
         "The expert's path of question `id`: (poses (n, 3) float64 x, z, heading; actions "
         "(n,) int32), action i taken at pose i, the last one stop.")
      .def("__len__", [](const eqa::Dataset& d) { return d.questions.size(); });
}

}  // namespace nmc::python
