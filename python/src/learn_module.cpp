// pgmreg.pgm, learning: Bayesian networks, forward sampling, samples CSV files and EM. Data sets
// are NumPy int arrays with one row per sample and one column per variable (or per listed
// column), -1 where a value is missing.

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include "bindings.hpp"
#include "pgm/error.hpp"
#include "pgm/io/samples_csv.hpp"
#include "pgm/io/uai.hpp"
#include "pgm/learn/em.hpp"

namespace py = pybind11;

namespace pgmreg_python {
namespace {

using IntArray = py::array_t<int, py::array::c_style | py::array::forcecast>;

IntArray to_array(const std::vector<std::vector<int>>& rows, std::size_t columns) {
  IntArray out({py::ssize_t(rows.size()), py::ssize_t(columns)});
  int* p = out.mutable_data();
  for (const auto& row : rows) p = std::copy(row.begin(), row.end(), p);
  return out;
}

pgm::Samples to_samples(const IntArray& data, std::vector<int> columns) {
  if (data.ndim() != 2)
    throw pgm::Error("data must be a 2-D array: one row per sample, one column per variable");
  const auto rows = std::size_t(data.shape(0)), cols = std::size_t(data.shape(1));
  if (columns.empty())
    for (std::size_t c = 0; c < cols; ++c) columns.push_back(int(c));
  if (columns.size() != cols)
    throw pgm::Error("data has " + std::to_string(cols) + " columns, but " +
                     std::to_string(columns.size()) + " are named");
  pgm::Samples s{std::move(columns), std::vector<std::vector<int>>(rows)};
  const int* p = data.data();
  for (auto& row : s.rows) {
    row.assign(p, p + cols);
    p += cols;
  }
  return s;
}

}  // namespace

void bind_learn(py::module_& m) {
  py::class_<pgm::BayesNet>(m, "BayesNet",
                            "A FactorGraph whose factors are P(child | parents), one per variable.")
      .def(py::init<pgm::FactorGraph, std::vector<int>>(), py::arg("graph"), py::arg("child"),
           "child[f]: the child of factor f; checks one table per variable, no cycle, rows "
           "summing to 1")
      .def_static(
          "read",
          [](const std::filesystem::path& path, bool structure_only) {
            const pgm::UaiModel model = pgm::read_uai_model(path);
            return structure_only ? pgm::BayesNet::structure_from_uai(model)
                                  : pgm::BayesNet::from_uai(model);
          },
          py::arg("path"), py::arg("structure_only") = false,
          "a UAI BAYES file (each child listed last); structure_only: uniform tables")
      .def(
          "write",
          [](const pgm::BayesNet& n, const std::filesystem::path& path) {
            pgm::write_uai_model(path, n.to_uai());
          },
          py::arg("path"), "as a UAI BAYES file, each child listed last")
      .def_property_readonly("graph", &pgm::BayesNet::graph)
      .def_property_readonly("num_vars", &pgm::BayesNet::num_vars)
      .def("child", &pgm::BayesNet::child, py::arg("factor"))
      .def("cpt_of", &pgm::BayesNet::cpt_of, py::arg("var"))
      .def_property_readonly("topological_order", &pgm::BayesNet::topological_order)
      .def("with_uniform_tables", &pgm::BayesNet::with_uniform_tables);

  m.def(
      "forward_sample",
      [](const pgm::BayesNet& net, std::size_t count, std::uint64_t seed) {
        std::vector<std::vector<int>> rows;
        {
          py::gil_scoped_release release;
          rows = pgm::forward_sample(net, count, seed);
        }
        return to_array(rows, net.num_vars());
      },
      py::arg("net"), py::arg("count"), py::arg("seed") = 1,
      "count x num_vars int array of exact samples; sample i depends on seed and i only");

  py::class_<pgm::EmOptions>(m, "EmOptions")
      .def(py::init<>())
      .def_readwrite("pseudo_count", &pgm::EmOptions::pseudo_count)
      .def_readwrite("max_iterations", &pgm::EmOptions::max_iterations)
      .def_readwrite("tolerance", &pgm::EmOptions::tolerance)
      .def_readwrite("inference", &pgm::EmOptions::inference);
  py::class_<pgm::EmResult>(m, "EmResult")
      .def_readonly("net", &pgm::EmResult::net)
      .def_readonly("log_likelihood", &pgm::EmResult::log_likelihood)
      .def_readonly("objective", &pgm::EmResult::objective)
      .def_readonly("iterations", &pgm::EmResult::iterations)
      .def_readonly("converged", &pgm::EmResult::converged);
  m.def(
      "learn_em",
      [](const pgm::BayesNet& start, const IntArray& data, std::vector<int> columns,
         const pgm::EmOptions& options) {
        const pgm::Samples samples = to_samples(data, std::move(columns));
        py::gil_scoped_release release;
        return pgm::learn_em(start, samples, options);
      },
      py::arg("start"), py::arg("data"), py::arg("columns") = std::vector<int>{},
      py::arg("options") = pgm::EmOptions{},
      "EM from the start's tables; data: samples x columns ints, -1 missing; columns: the "
      "variable of each column (default 0, 1, ...)");

  m.def(
      "read_samples_csv",
      [](const std::filesystem::path& path, const std::vector<int>& cards) {
        const pgm::Samples s = pgm::read_samples_csv(path, cards);
        return py::make_tuple(s.columns, to_array(s.rows, s.columns.size()));
      },
      py::arg("path"), py::arg("cards"), "(columns, data): data an int array, -1 missing");
  m.def(
      "write_samples_csv",
      [](const std::filesystem::path& path, const IntArray& data, std::vector<int> columns) {
        pgm::write_samples_csv(path, to_samples(data, std::move(columns)));
      },
      py::arg("path"), py::arg("data"), py::arg("columns") = std::vector<int>{});
}

}  // namespace pgmreg_python
