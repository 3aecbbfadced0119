// pgmreg.pgm: the engine's models, evidence, algorithms and file formats for Python.
//
// Conventions: arrays come and go as NumPy arrays; potentials and unaries are natural-log values,
// as in C++; a semiring is "sum" or "max", an algorithm its pgm-infer name. Inference releases
// the GIL, so Python threads may run other models meanwhile (a model must not be changed while
// it is being solved).

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include "bindings.hpp"
#include "pgm/error.hpp"
#include "pgm/graph.hpp"
#include "pgm/infer/solve.hpp"
#include "pgm/io/libdai_fg.hpp"
#include "pgm/io/uai.hpp"
#include "pgm/potentials.hpp"

namespace py = pybind11;

namespace pgmreg_python {
namespace {

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;
using IntArray = py::array_t<int, py::array::c_style | py::array::forcecast>;

pgm::Semiring semiring_of(const std::string& name) {
  if (name == "sum") return pgm::Semiring::Sum;
  if (name == "max") return pgm::Semiring::Max;
  throw pgm::Error("semiring must be \"sum\" or \"max\", not \"" + name + "\"");
}

std::vector<double> to_vector(const Array& a, const char* what) {
  if (a.ndim() != 1) throw pgm::Error(std::string(what) + " must be a 1-D array");
  return {a.data(), a.data() + a.size()};
}

// N x 3 (or N x 2, N x 1) points for a DistancePotential.
std::vector<pgm::DistancePotential::Point> to_points(const Array& a, const char* what) {
  if (a.ndim() != 2 || a.shape(1) < 1 || a.shape(1) > 3)
    throw pgm::Error(std::string(what) + " must be an N x 3 (or N x 2, N x 1) array");
  std::vector<pgm::DistancePotential::Point> out(std::size_t(a.shape(0)), {0.0, 0.0, 0.0});
  const auto r = a.unchecked<2>();
  for (py::ssize_t i = 0; i < a.shape(0); ++i)
    for (py::ssize_t d = 0; d < a.shape(1); ++d) out[std::size_t(i)][std::size_t(d)] = r(i, d);
  return out;
}

Array to_array(std::span<const double> v) {
  Array out(py::ssize_t(v.size()));
  std::copy(v.begin(), v.end(), out.mutable_data());
  return out;
}

// A factor's log table as an array with one axis per variable of its (sorted) scope.
Array factor_table(const pgm::TableFactor& f) {
  std::vector<py::ssize_t> shape;
  for (const pgm::Var& v : f.scope()) shape.push_back(v.card);
  Array out(shape);
  std::copy(f.log_values().begin(), f.log_values().end(), out.mutable_data());
  return out;
}

std::vector<pgm::Var> scope_of(const std::vector<int>& vars, const std::vector<int>& cards) {
  if (vars.size() != cards.size())
    throw pgm::ModelError("a factor needs one card per variable (" + std::to_string(vars.size()) +
                          " variables, " + std::to_string(cards.size()) + " cards)");
  std::vector<pgm::Var> scope;
  for (std::size_t k = 0; k < vars.size(); ++k) scope.push_back({vars[k], cards[k]});
  return scope;
}

// From values over `vars` in the caller's order (C order, the last variable fastest): linear
// probabilities, or natural logs with log=True.
pgm::TableFactor make_factor(const std::vector<int>& vars, const std::vector<int>& cards,
                             const Array& values, bool log) {
  const std::vector<pgm::Var> scope = scope_of(vars, cards);
  std::vector<double> v(values.data(), values.data() + values.size());
  if (!log) return pgm::TableFactor::from_values(scope, v);
  // Logs in the caller's order: exponentiate relative to the largest so the reorder goes through
  // from_values without underflow, then add the largest back.
  double top = -std::numeric_limits<double>::infinity();
  for (double x : v) {
    if (std::isnan(x) || x == std::numeric_limits<double>::infinity())
      throw pgm::ModelError("a factor's log values must be finite or -inf");
    top = std::max(top, x);
  }
  if (top == -std::numeric_limits<double>::infinity()) top = 0.0;
  for (double& x : v) x = std::exp(x - top);
  pgm::TableFactor f = pgm::TableFactor::from_values(scope, v);
  for (double& x : f.log_values()) x += top;
  return f;
}

py::dict kernels_of(const pgm::InferenceResult& r) {
  py::dict d;
  for (const auto& [k, n] : r.kernels) d[py::str(k)] = n;
  return d;
}

// An Evidence from None, a dict {variable: state}, or an Evidence.
pgm::Evidence evidence_of(const py::object& o) {
  if (o.is_none()) return {};
  if (py::isinstance<pgm::Evidence>(o)) return o.cast<pgm::Evidence>();
  if (py::isinstance<py::dict>(o)) {
    pgm::Evidence e;
    for (const auto& [k, v] : o.cast<py::dict>()) e.observe(k.cast<int>(), v.cast<int>());
    return e;
  }
  throw pgm::Error("evidence must be None, a dict {variable: state} or an Evidence");
}

// Binds an inference function `fn(model, evidence, options)` for each model type in Models:
// evidence None, a dict or an Evidence; the GIL released while it runs. With a semiring, `fn`
// takes it as a third argument and Python passes "sum" or "max".
template <class Options, class... Models, class Fn>
void def_inference(py::module_& m, const char* name, Fn fn, const char* doc) {
  (m.def(
       name,
       [fn](const Models& g, const py::object& evidence, const Options& options) {
         const pgm::Evidence e = evidence_of(evidence);
         py::gil_scoped_release release;
         return fn(g, e, options);
       },
       py::arg("model"), py::arg("evidence") = py::none(), py::arg("options") = Options{}, doc),
   ...);
}
template <class Options, class... Models, class Fn>
void def_inference_in(py::module_& m, const char* name, Fn fn, const char* doc) {
  (m.def(
       name,
       [fn](const Models& g, const py::object& evidence, const std::string& semiring,
            const Options& options) {
         const pgm::Evidence e = evidence_of(evidence);
         const pgm::Semiring s = semiring_of(semiring);
         py::gil_scoped_release release;
         return fn(g, e, s, options);
       },
       py::arg("model"), py::arg("evidence") = py::none(), py::arg("semiring") = "sum",
       py::arg("options") = Options{}, doc),
   ...);
}

}  // namespace

void bind_pgm(py::module_& m) {
  m.doc() = "pgm: discrete graphical models, exact and approximate inference, UAI and libDAI files";

  // One Python exception per C++ error type, all under pgm.Error (a RuntimeError).
  static py::exception<pgm::Error> error(m, "Error", PyExc_RuntimeError);
  static py::exception<pgm::ParseError> parse_error(m, "ParseError", error.ptr());
  static py::exception<pgm::ModelError> model_error(m, "ModelError", error.ptr());
  static py::exception<pgm::EvidenceError> evidence_error(m, "EvidenceError", error.ptr());
  static py::exception<pgm::MemoryBudgetError> budget_error(m, "MemoryBudgetError", error.ptr());
  static py::exception<pgm::UnsupportedError> unsupported_error(m, "UnsupportedError", error.ptr());
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const pgm::ParseError& e) {
      PyErr_SetString(parse_error.ptr(), e.what());
    } catch (const pgm::ModelError& e) {
      PyErr_SetString(model_error.ptr(), e.what());
    } catch (const pgm::EvidenceError& e) {
      PyErr_SetString(evidence_error.ptr(), e.what());
    } catch (const pgm::MemoryBudgetError& e) {
      PyErr_SetString(budget_error.ptr(), e.what());
    } catch (const pgm::UnsupportedError& e) {
      PyErr_SetString(unsupported_error.ptr(), e.what());
    } catch (const pgm::Error& e) {
      PyErr_SetString(error.ptr(), e.what());
    }
  });

  py::class_<pgm::TableFactor>(m, "Factor",
                               "A dense factor, stored as natural-log values over its scope "
                               "sorted by variable id (the last variable fastest).")
      .def(py::init(&make_factor), py::arg("variables"), py::arg("cards"), py::arg("values"),
           py::arg("log") = false,
           "values: listed over `variables` in their given order, C order (the last fastest); "
           "probabilities, or natural logs with log=True")
      .def_property_readonly("variables",
                             [](const pgm::TableFactor& f) {
                               std::vector<int> ids;
                               for (const pgm::Var& v : f.scope()) ids.push_back(v.id);
                               return ids;
                             })
      .def_property_readonly("cards",
                             [](const pgm::TableFactor& f) {
                               std::vector<int> cards;
                               for (const pgm::Var& v : f.scope()) cards.push_back(v.card);
                               return cards;
                             })
      .def_property_readonly("log_values", &factor_table,
                             "the log table, one axis per variable of `variables`")
      .def("__mul__", [](const pgm::TableFactor& a, const pgm::TableFactor& b) { return a * b; })
      .def(
          "marginal",
          [](const pgm::TableFactor& f, const std::vector<int>& keep, const std::string& semiring) {
            std::vector<pgm::Var> vars;
            for (int id : keep) {
              const int k = f.scope().position(id);
              if (k < 0)
                throw pgm::ModelError("marginal: variable " + std::to_string(id) +
                                      " is not in the factor's scope");
              vars.push_back(f.scope()[std::size_t(k)]);
            }
            return f.marginal(pgm::VarSet(vars), semiring_of(semiring));
          },
          py::arg("keep"), py::arg("semiring") = "sum")
      .def(
          "reduce",
          [](const pgm::TableFactor& f, int var, int state) { return f.reduce(var, state); },
          py::arg("variable"), py::arg("state"))
      .def("normalised", &pgm::TableFactor::normalised)
      .def("log_sum", &pgm::TableFactor::log_sum)
      .def("entropy", &pgm::TableFactor::entropy)
      .def("__len__", &pgm::TableFactor::size);

  py::class_<pgm::FactorGraph>(m, "FactorGraph", "Variables and dense factors.")
      .def(py::init<>())
      .def(py::init<std::vector<int>>(), py::arg("cards"))
      .def("add_variable", &pgm::FactorGraph::add_variable, py::arg("card"),
           py::arg("name") = std::string())
      .def("add_factor", &pgm::FactorGraph::add_factor, py::arg("factor"))
      .def_property_readonly("num_vars", &pgm::FactorGraph::num_vars)
      .def_property_readonly("num_factors", &pgm::FactorGraph::num_factors)
      .def_property_readonly("cards", &pgm::FactorGraph::cards)
      .def_property_readonly("factors", &pgm::FactorGraph::factors)
      .def(
          "log_score",
          [](const pgm::FactorGraph& g, const std::vector<int>& a) {
            if (a.size() != g.num_vars())
              throw pgm::Error("log_score: the assignment needs one state per variable");
            return g.log_score(a);
          },
          py::arg("assignment"), "the sum of the factors' log values at a full assignment");

  py::class_<pgm::PairwisePotential, std::shared_ptr<pgm::PairwisePotential>>(
      m, "PairwisePotential", "log psi(i, j) between a row and a column variable's states")
      .def_property_readonly("rows", &pgm::PairwisePotential::rows)
      .def_property_readonly("cols", &pgm::PairwisePotential::cols)
      .def_property_readonly("name", &pgm::PairwisePotential::name)
      .def("log_psi", &pgm::PairwisePotential::log_psi, py::arg("i"), py::arg("j"));
  py::class_<pgm::TablePotential, pgm::PairwisePotential, std::shared_ptr<pgm::TablePotential>>(
      m, "TablePotential")
      .def(py::init([](const Array& table) {
             if (table.ndim() != 2) throw pgm::ModelError("a table potential needs a 2-D array");
             return std::make_shared<pgm::TablePotential>(
                 int(table.shape(0)), int(table.shape(1)),
                 std::vector<double>(table.data(), table.data() + table.size()));
           }),
           py::arg("log_table"), "rows x cols natural-log values");
  py::class_<pgm::DistancePotential, pgm::PairwisePotential,
             std::shared_ptr<pgm::DistancePotential>>(
      m, "DistancePotential",
      "log psi(i, j) = -(a - |p_i - q_j|)^2 / (2 delta^2), computed on the fly with exact fast "
      "kernels (no table)")
      .def(py::init([](const Array& rows, const Array& cols, double a, double delta) {
             return std::make_shared<pgm::DistancePotential>(to_points(rows, "row points"),
                                                             to_points(cols, "column points"),
                                                             pgm::GaussianProfile{a, delta});
           }),
           py::arg("row_points"), py::arg("col_points"), py::arg("a"), py::arg("delta"));
  py::class_<pgm::SeparablePotential, pgm::PairwisePotential,
             std::shared_ptr<pgm::SeparablePotential>>(
      m, "SeparablePotential", "log psi(i, j) = -(a - (g_i + h_j))^2 / (2 delta^2)")
      .def(py::init([](const Array& g, const Array& h, double a, double delta) {
             return std::make_shared<pgm::SeparablePotential>(to_vector(g, "g"), to_vector(h, "h"),
                                                              pgm::GaussianProfile{a, delta});
           }),
           py::arg("g"), py::arg("h"), py::arg("a"), py::arg("delta"));

  py::class_<pgm::PairwiseMRF>(m, "PairwiseMRF",
                               "Variables with log unaries and edges carrying pairwise potentials")
      .def(py::init<std::vector<int>>(), py::arg("cards"))
      .def("add_variable", &pgm::PairwiseMRF::add_variable, py::arg("card"))
      .def(
          "set_unary",
          [](pgm::PairwiseMRF& mrf, int var, const Array& log_unary) {
            if (var < 0 || std::size_t(var) >= mrf.num_vars())
              throw pgm::ModelError("set_unary: no variable " + std::to_string(var));
            mrf.set_unary(var, to_vector(log_unary, "a unary"));
          },
          py::arg("variable"), py::arg("log_unary"))
      .def(
          "add_edge",
          [](pgm::PairwiseMRF& mrf, int u, int v, std::shared_ptr<pgm::PairwisePotential> psi) {
            return mrf.add_edge(u, v, std::move(psi));
          },
          py::arg("u"), py::arg("v"), py::arg("potential"))
      .def_property_readonly("num_vars", &pgm::PairwiseMRF::num_vars)
      .def_property_readonly("num_edges", &pgm::PairwiseMRF::num_edges)
      .def_property_readonly("cards", &pgm::PairwiseMRF::cards)
      .def(
          "log_score",
          [](const pgm::PairwiseMRF& g, const std::vector<int>& a) {
            if (a.size() != g.num_vars())
              throw pgm::Error("log_score: the assignment needs one state per variable");
            return g.log_score(a);
          },
          py::arg("assignment"))
      .def("to_factor_graph", [](const pgm::PairwiseMRF& g) { return g.to_factor_graph(); })
      .def_static("from_factor_graph", &pgm::PairwiseMRF::from_factor_graph, py::arg("graph"));

  py::class_<pgm::Evidence>(m, "Evidence", "Hard and soft observations, kept apart from a model")
      .def(py::init<>())
      .def(py::init([](const py::dict& d) { return evidence_of(d); }), py::arg("observed"),
           "from {variable: state}")
      .def("observe", &pgm::Evidence::observe, py::arg("variable"), py::arg("state"))
      .def(
          "set_likelihood",
          [](pgm::Evidence& e, int var, const Array& l) {
            e.set_likelihood(var, to_vector(l, "a likelihood"));
          },
          py::arg("variable"), py::arg("likelihood"))
      .def("clear", &pgm::Evidence::clear, py::arg("variable"))
      .def_property_readonly("hard", &pgm::Evidence::hard)
      .def("__bool__", [](const pgm::Evidence& e) { return !e.empty(); });

  py::class_<pgm::InferenceResult>(m, "InferenceResult")
      .def_property_readonly("semiring",
                             [](const pgm::InferenceResult& r) {
                               return r.semiring == pgm::Semiring::Sum ? "sum" : "max";
                             })
      .def_readonly("algorithm", &pgm::InferenceResult::algorithm)
      .def_property_readonly("beliefs",
                             [](const pgm::InferenceResult& r) {
                               py::list out;
                               for (const auto& b : r.beliefs) out.append(to_array(b));
                               return out;
                             })
      .def_property_readonly("map",
                             [](const pgm::InferenceResult& r) {
                               IntArray out(py::ssize_t(r.map.size()));
                               std::copy(r.map.begin(), r.map.end(), out.mutable_data());
                               return out;
                             })
      .def_property_readonly("factor_beliefs",
                             [](const pgm::InferenceResult& r) {
                               py::list out;
                               for (const auto& b : r.factor_beliefs) out.append(to_array(b));
                               return out;
                             })
      .def_readonly("log_z", &pgm::InferenceResult::log_z)
      .def_readonly("bound", &pgm::InferenceResult::bound)
      .def_readonly("r_hat", &pgm::InferenceResult::r_hat)
      .def_readonly("ess", &pgm::InferenceResult::ess)
      .def_readonly("exact", &pgm::InferenceResult::exact)
      .def_readonly("converged", &pgm::InferenceResult::converged)
      .def_readonly("iterations", &pgm::InferenceResult::iterations)
      .def_readonly("residual", &pgm::InferenceResult::residual)
      .def_readonly("pruned_states", &pgm::InferenceResult::pruned_states)
      .def_property_readonly("kernels", &kernels_of);

  // The algorithms' options, field by field as in C++.
  py::class_<pgm::MessageOptions>(m, "MessageOptions")
      .def(py::init<>())
      .def_property(
          "kernel", [](const pgm::MessageOptions& o) { return pgm::to_string(o.kernel); },
          [](pgm::MessageOptions& o, const std::string& k) {
            o.kernel = pgm::message_kernel_from_string(k);
          })
      .def_readwrite("sum_tolerance", &pgm::MessageOptions::sum_tolerance)
      .def_readwrite("sum_absolute_tolerance", &pgm::MessageOptions::sum_absolute_tolerance);
  py::class_<pgm::TreeBPOptions>(m, "TreeBPOptions")
      .def(py::init<>())
      .def_readwrite("messages", &pgm::TreeBPOptions::messages)
      .def_readwrite("root", &pgm::TreeBPOptions::root)
      .def_readwrite("prune_for_map", &pgm::TreeBPOptions::prune_for_map)
      .def_readwrite("map_only", &pgm::TreeBPOptions::map_only);
  py::class_<pgm::LoopyBPOptions>(m, "LoopyBPOptions")
      .def(py::init<>())
      .def_property(
          "schedule",
          [](const pgm::LoopyBPOptions& o) {
            return o.schedule == pgm::LoopySchedule::Flooding ? "flooding" : "residual";
          },
          [](pgm::LoopyBPOptions& o, const std::string& s) {
            if (s != "flooding" && s != "residual")
              throw pgm::Error("schedule must be \"flooding\" or \"residual\"");
            o.schedule =
                s == "flooding" ? pgm::LoopySchedule::Flooding : pgm::LoopySchedule::Residual;
          })
      .def_readwrite("tolerance", &pgm::LoopyBPOptions::tolerance)
      .def_readwrite("max_iterations", &pgm::LoopyBPOptions::max_iterations)
      .def_readwrite("damping", &pgm::LoopyBPOptions::damping)
      .def_readwrite("messages", &pgm::LoopyBPOptions::messages);
  py::class_<pgm::JunctionTreeOptions>(m, "JunctionTreeOptions")
      .def(py::init<>())
      .def_readwrite("max_clique_bytes", &pgm::JunctionTreeOptions::max_clique_bytes)
      .def_readwrite("max_total_bytes", &pgm::JunctionTreeOptions::max_total_bytes)
      .def_readwrite("factor_beliefs", &pgm::JunctionTreeOptions::factor_beliefs);
  py::class_<pgm::BruteForceOptions>(m, "BruteForceOptions")
      .def(py::init<>())
      .def_readwrite("max_states", &pgm::BruteForceOptions::max_states);
  py::class_<pgm::TrwsOptions>(m, "TrwsOptions")
      .def(py::init<>())
      .def_readwrite("max_iterations", &pgm::TrwsOptions::max_iterations)
      .def_readwrite("tolerance", &pgm::TrwsOptions::tolerance)
      .def_readwrite("messages", &pgm::TrwsOptions::messages);
  py::class_<pgm::GibbsOptions>(m, "GibbsOptions")
      .def(py::init<>())
      .def_readwrite("chains", &pgm::GibbsOptions::chains)
      .def_readwrite("samples", &pgm::GibbsOptions::samples)
      .def_readwrite("burn_in", &pgm::GibbsOptions::burn_in)
      .def_readwrite("thin", &pgm::GibbsOptions::thin)
      .def_readwrite("seed", &pgm::GibbsOptions::seed)
      .def_readwrite("block_states", &pgm::GibbsOptions::block_states);
  py::class_<pgm::SolveOptions>(m, "SolveOptions")
      .def(py::init<>())
      .def_property(
          "algorithm", [](const pgm::SolveOptions& o) { return pgm::to_string(o.algorithm); },
          [](pgm::SolveOptions& o, const std::string& a) {
            o.algorithm = pgm::algorithm_from_string(a);
          })
      .def_readwrite("tree", &pgm::SolveOptions::tree)
      .def_readwrite("junction_tree", &pgm::SolveOptions::junction_tree)
      .def_readwrite("loopy", &pgm::SolveOptions::loopy)
      .def_readwrite("brute_force", &pgm::SolveOptions::brute_force)
      .def_readwrite("trws", &pgm::SolveOptions::trws)
      .def_readwrite("gibbs", &pgm::SolveOptions::gibbs);

  m.def(
      "solve",
      [](const pgm::FactorGraph& g, const py::object& evidence, const std::string& semiring,
         const std::string& algorithm, const pgm::SolveOptions& options) {
        pgm::SolveOptions o = options;
        if (algorithm != "auto" || options.algorithm == pgm::Algorithm::Auto)
          o.algorithm = pgm::algorithm_from_string(algorithm);
        const pgm::Evidence e = evidence_of(evidence);
        const pgm::Semiring s = semiring_of(semiring);
        py::gil_scoped_release release;
        return pgm::solve(g, e, s, o);
      },
      py::arg("model"), py::arg("evidence") = py::none(), py::arg("semiring") = "sum",
      py::arg("algorithm") = "auto", py::arg("options") = pgm::SolveOptions{},
      "picks the algorithm (auto: tree BP on forests, else the junction tree within its budget, "
      "else loopy BP) or runs the one named: tree, jtree, loopy, brute, trws (max), gibbs (sum)");

  // Each algorithm on a factor graph, and on a pairwise MRF where C++ has that overload.
  using pgm::FactorGraph, pgm::PairwiseMRF, pgm::Evidence, pgm::Semiring;
  def_inference_in<pgm::TreeBPOptions, FactorGraph, PairwiseMRF>(
      m, "tree_bp",
      [](const auto& g, const Evidence& e, Semiring s, const auto& o) {
        return pgm::tree_bp(g, e, s, o);
      },
      "exact belief propagation on a forest");
  def_inference_in<pgm::LoopyBPOptions, FactorGraph, PairwiseMRF>(
      m, "loopy_bp",
      [](const auto& g, const Evidence& e, Semiring s, const auto& o) {
        return pgm::loopy_bp(g, e, s, o);
      },
      "loopy belief propagation (Bethe log Z)");
  def_inference_in<pgm::JunctionTreeOptions, FactorGraph>(
      m, "junction_tree",
      [](const auto& g, const Evidence& e, Semiring s, const auto& o) {
        return pgm::junction_tree(g, e, s, o);
      },
      "exact inference on a junction tree (min-fill)");
  def_inference_in<pgm::BruteForceOptions, FactorGraph>(
      m, "brute_force",
      [](const auto& g, const Evidence& e, Semiring s, const auto& o) {
        return pgm::brute_force(g, e, s, o);
      },
      "enumeration: the oracle for small models");
  // TRW-S is max-only and Gibbs sum-only: no semiring argument.
  def_inference<pgm::TrwsOptions, FactorGraph, PairwiseMRF>(
      m, "trws", [](const auto& g, const Evidence& e, const auto& o) { return pgm::trws(g, e, o); },
      "TRW-S MAP on a pairwise model, with an upper bound (result.bound)");
  def_inference<pgm::GibbsOptions, FactorGraph, PairwiseMRF>(
      m, "gibbs",
      [](const auto& g, const Evidence& e, const auto& o) { return pgm::gibbs(g, e, o); },
      "Gibbs sampling for marginals, with R-hat and effective sample size");

  // Files.
  m.def(
      "read_uai_model",
      [](const std::filesystem::path& path, std::size_t budget) {
        pgm::UaiModel model = pgm::read_uai_model(path, budget);
        return py::make_tuple(model.type, std::move(model.graph));
      },
      py::arg("path"), py::arg("budget_bytes") = pgm::kDefaultModelBudgetBytes,
      "(type, FactorGraph): type is \"MARKOV\" or \"BAYES\"");
  m.def(
      "write_uai_model",
      [](const std::filesystem::path& path, const pgm::FactorGraph& g, const std::string& type) {
        pgm::write_uai_model(path, g, type);
      },
      py::arg("path"), py::arg("graph"), py::arg("type") = "MARKOV");
  m.def("read_uai_evidence", &pgm::read_uai_evidence, py::arg("path"), py::arg("graph"),
        "one Evidence per sample in the file");
  m.def(
      "write_uai_result",
      [](const std::filesystem::path& path, const std::string& task,
         const pgm::InferenceResult& r) {
        const auto t = pgm::uai_task_from_name(task);
        if (!t) throw pgm::Error("task must be PR, MAR or MAP, not \"" + task + "\"");
        pgm::write_uai_result(path, *t, r);
      },
      py::arg("path"), py::arg("task"), py::arg("result"));
  m.def(
      "read_uai_result",
      [](const std::filesystem::path& path) {
        const pgm::UaiResult r = pgm::read_uai_result(path);
        py::list solutions;
        for (const pgm::UaiSolution& s : r.solutions) {
          py::dict d;
          d["log10_z"] = s.log10_z;
          py::list marginals;
          for (const auto& b : s.marginals) marginals.append(to_array(b));
          d["marginals"] = marginals;
          d["assignment"] = s.assignment;
          solutions.append(d);
        }
        py::dict out;
        out["task"] = std::string(pgm::uai_task_name(r.task));
        out["solutions"] = solutions;
        return out;
      },
      py::arg("path"), "a UAI result file: {task, solutions: [{log10_z, marginals, assignment}]}");
  m.def(
      "read_libdai_fg",
      [](const std::filesystem::path& path, std::size_t budget) {
        return pgm::read_libdai_fg(path, budget);
      },
      py::arg("path"), py::arg("budget_bytes") = pgm::kDefaultModelBudgetBytes);
  m.def(
      "write_libdai_fg",
      [](const std::filesystem::path& path, const pgm::FactorGraph& g) {
        pgm::write_libdai_fg(path, g);
      },
      py::arg("path"), py::arg("graph"));
}

}  // namespace pgmreg_python
