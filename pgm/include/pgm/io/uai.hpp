#pragma once
// The UAI inference-competition text formats: model files (MARKOV / BAYES), evidence files and
// result files (PR, MAR, MAP). /work/shared/data/uai/FORMAT.md describes the dialects.
//
// Readers check everything and throw pgm::ParseError naming the file and the 1-based line of the
// offending token; they never return a half-read model. Variables and factors are numbered from
// 0, as in the files.

#include <cstddef>
#include <filesystem>
#include <istream>
#include <optional>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

#include "pgm/evidence.hpp"
#include "pgm/graph.hpp"
#include "pgm/infer/result.hpp"

namespace pgm {

// ---- Model files ------------------------------------------------------------------------------

struct UaiModel {
  std::string type;   // "MARKOV" or "BAYES", as the header says (BAYES tables are not assumed
                      // to be normalised)
  FactorGraph graph;  // variables 0..n-1, factors in file order
  // Each factor's variables in the order the file lists them (the graph's factors hold them
  // sorted). In a BAYES file the last is the factor's child, the others its parents.
  std::vector<std::vector<int>> scopes;
};

// Reads a model. Tokens are separated by any whitespace (line breaks carry no meaning); lines
// starting with 'c' are comments (UAI 2016). Tables list the LAST scope variable fastest; the
// scope need not be sorted. A domain size of 1 and a scope of 0 variables (a constant) are
// accepted. When the tables together would take more than `budget_bytes` the reader throws
// MemoryBudgetError (naming the file and line) before allocating any of them; each table is held
// once while reading.
UaiModel read_uai_model(const std::filesystem::path& file,
                        std::size_t budget_bytes = kDefaultModelBudgetBytes);
// The same from a stream; `name` stands for the file in error messages.
UaiModel read_uai_model_from(std::istream& in, const std::string& name,
                             std::size_t budget_bytes = kDefaultModelBudgetBytes);

// Writes `graph` as a UAI model (each scope in ascending variable order). `type` is the header
// word, "MARKOV" or "BAYES". The path version writes atomically.
void write_uai_model(std::ostream& out, const FactorGraph& graph, std::string_view type = "MARKOV");
void write_uai_model(const std::filesystem::path& file, const FactorGraph& graph,
                     std::string_view type = "MARKOV");
// Writes `model` with each scope in the order `model.scopes` lists it (a BAYES child stays
// last); an empty `scopes` means ascending order. Throws Error when a listed scope is not a
// permutation of its factor's variables.
void write_uai_model(std::ostream& out, const UaiModel& model);
void write_uai_model(const std::filesystem::path& file, const UaiModel& model);

// ---- Evidence files ---------------------------------------------------------------------------

// Reads hard evidence for `graph`, one Evidence per sample. All three dialects are accepted:
// UAI 2014+ (`k v_1 x_1 ... v_k x_k`, also UAI 2006/2008 which puts the pairs on the next line)
// give one sample; UAI 2010/PIC2011 (`S`, then S lines `k v_1 x_1 ...`) give S samples. The
// 2010 dialect is recognised as libDAI does: a first line with one token followed by a line with
// an odd number of tokens. A file holding just `0` gives one empty Evidence. A variable or value
// out of range, or one variable observed with two different values, is a ParseError.
std::vector<Evidence> read_uai_evidence(const std::filesystem::path& file,
                                        const FactorGraph& graph);
std::vector<Evidence> read_uai_evidence_from(std::istream& in, const std::string& name,
                                             const FactorGraph& graph);

// Writes the hard evidence of `evidence` in the one-line UAI 2014 dialect. Throws
// UnsupportedError when it holds soft evidence, which the format cannot express.
void write_uai_evidence(std::ostream& out, const Evidence& evidence);

// ---- Result files -----------------------------------------------------------------------------

enum class UaiTask { PR, MAR, MAP };

// "PR", "MAR", "MAP".
std::string_view uai_task_name(UaiTask task);
// The task a result-file header or command line names: PR, MAR, MAP or MPE (= MAP); nullopt
// for anything else (MMAP included).
std::optional<UaiTask> uai_task_from_name(std::string_view name);

// One answer in a result file.
struct UaiSolution {
  double log10_z = 0.0;                        // PR: log10 of Z (or of P(e)); -inf when Z = 0
  std::vector<std::vector<double>> marginals;  // MAR: one distribution per variable
  std::vector<int> assignment;                 // MAP: one state per variable
};

struct UaiResult {
  UaiTask task = UaiTask::PR;
  // One solution per evidence sample: a UAI 2014+ file holds one; a UAI 2010/PIC2011 file
  // (with a sample count line) holds as many as it says.
  std::vector<UaiSolution> solutions;
};

// Writes the 2014-style result of one inference run: the task line, then one solution line.
//   PR : log10 Z, i.e. result.log_z / ln 10 (needs a sum-product result)
//   MAR: n  d_0 p_0,0 ... p_0,d_0-1  d_1 ...   (result.beliefs; needs a sum-product result)
//   MAP: n  x_0 ... x_n-1                       (result.map; needs a max-product result)
// Numbers are printed so that they read back exactly. Throws pgm::Error when `result` does not
// carry what the task needs (wrong semiring, NaN log Z, no assignment). The path version writes
// atomically.
void write_uai_result(std::ostream& out, UaiTask task, const InferenceResult& result);
void write_uai_result(const std::filesystem::path& file, UaiTask task,
                      const InferenceResult& result);

// Reads a result file. Only the block after the last `-BEGIN-` line counts; `MPE` reads as MAP;
// both the 2014 layout and the 2010/PIC2011 layout (a sample count before the solutions) are
// accepted. Values are checked (probabilities finite and non-negative, states non-negative) but
// not against a model: compare sizes with the model yourself.
UaiResult read_uai_result(const std::filesystem::path& file);
UaiResult read_uai_result_from(std::istream& in, const std::string& name);

}  // namespace pgm
