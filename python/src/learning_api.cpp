// The evaluation of the learning experiments, for Python code that trains its own models on
// affordflow's data: the same splits (RAND, 1OUT, LOFO, LOPO, seeded as the experiment seeds them)
// and the same metrics (MAE, percentage improvement over a baseline).
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include "convert.h"
#include "learning/evaluation.h"
#include "module.h"

namespace affordflow::python {

namespace {

py::array_t<int64_t> index_array(const std::vector<size_t>& rows) {
  py::array_t<int64_t> a(static_cast<py::ssize_t>(rows.size()));
  int64_t* out = a.mutable_data();
  for (size_t i = 0; i < rows.size(); ++i) out[i] = static_cast<int64_t>(rows[i]);
  return a;
}

}  // namespace

void register_learning_api(py::module_& a) {
  a.def(
      "make_splits",
      [](const PyDataset& d, const std::string& kind_name, int runs, int folds, uint64_t seed) {
        learning::SplitKind kind;
        if (!learning::parse_split(kind_name, kind))
          throw py::value_error("make_splits: unknown split '" + kind_name +
                                "' (RAND, 1OUT, LOFO, LOPO)");
        // Bounded: every split holds every trial's index (2^31 runs of 600 trials took 24 GB).
        if (runs < 0 || runs > 100000 || folds < 2 || folds > 1000)
          throw py::value_error("make_splits: runs 0 to 100000 and folds 2 to 1000");
        std::vector<learning::Split> splits;
        try {
          splits = learning::make_splits(d.value->trials, kind, runs, folds, seed);
        } catch (const std::invalid_argument& e) {
          throw py::value_error(std::string("make_splits: ") + e.what());
        }
        py::list out;
        for (const auto& s : splits) {
          py::dict item;
          item["label"] = s.label;
          item["train"] = index_array(s.train);
          item["test"] = index_array(s.test);
          out.append(item);
        }
        return out;
      },
      py::arg("dataset"), py::arg("split") = "RAND", py::arg("runs") = 50, py::arg("folds") = 4,
      py::arg("seed") = 1,
      "The experiment's splits of a dataset's trials: a list of {label, train, test} (row "
      "indices). RAND: `runs` splits, each the test fold of a random partition into `folds` "
      "folds stratified by tool-pose; 1OUT: one per tool (runs > 0: a seeded choice of that many "
      "tools); LOFO: one per family; LOPO: one per tool-pose. With the experiment's seed, runs "
      "and folds (results.json, graph.resolved.yaml) these are the splits its metrics came "
      "from.");
  a.def(
      "percentage_improvement",
      [](double mae, double mae_baseline) {
        return learning::percentage_improvement(mae, mae_baseline);
      },
      py::arg("mae"), py::arg("mae_baseline"),
      "PI = (MAE_BL - MAE) / MAE_BL in percent (the thesis's eq. 6.15); 0 when MAE_BL is 0.");
}

}  // namespace affordflow::python
