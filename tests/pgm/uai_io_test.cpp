// UAI model, evidence and result files: hand-checked small models written inline, round trips,
// one bad-input test per validation rule, and a truncation / corruption loop.

#include "pgm/io/uai.hpp"

#include <gtest/gtest.h>

#include "enumerate.hpp"

#include <cmath>
#include <fstream>
#include <numbers>
#include <random>
#include <sstream>
#include <string>

#include "pgm/error.hpp"
#include "test_support.hpp"

using namespace pgm;

namespace {

UaiModel model_from(const std::string& text, const std::string& name = "inline.uai") {
  std::istringstream in(text);
  return read_uai_model_from(in, name);
}

std::vector<Evidence> evidence_from(const std::string& text, const FactorGraph& graph,
                                    const std::string& name = "inline.evid") {
  std::istringstream in(text);
  return read_uai_evidence_from(in, name, graph);
}

UaiResult result_from(const std::string& text, const std::string& name = "inline.MAR") {
  std::istringstream in(text);
  return read_uai_result_from(in, name);
}

// Runs `parse` and checks that it throws a ParseError naming `file` at `line` whose message
// contains every fragment.
template <class Parse>
void expect_parse_error(Parse parse, const std::string& file, std::size_t line,
                        std::initializer_list<std::string> fragments) {
  try {
    parse();
    ADD_FAILURE() << "no error; expected one at " << file << ":" << line;
  } catch (const ParseError& e) {
    const std::string what = e.what();
    EXPECT_EQ(e.file(), file) << what;
    EXPECT_EQ(e.line(), line) << what;
    EXPECT_NE(what.find(file), std::string::npos) << what;
    for (const auto& fragment : fragments)
      EXPECT_NE(what.find(fragment), std::string::npos) << "'" << fragment << "' not in: " << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << "the message should be one line: " << what;
  }
}

void expect_model_error(const std::string& text, std::size_t line,
                        std::initializer_list<std::string> fragments) {
  expect_parse_error([&] { model_from(text, "bad.uai"); }, "bad.uai", line, fragments);
}

// Domain sizes 2, 3, 2, 1. Factor 0 has the unsorted scope (2 1 0): its table index is
// (x2*3 + x1)*2 + x0. Factor 1 is unary on variable 1, factor 2 pairs the size-1 variable 3 with
// variable 0 (index x3*2 + x0 = x0). The values use plain decimals and exponent notation.
const std::string kMarkov =
    "c a comment before the header\n"
    "MARKOV\n"
    "4\n"
    "2 3 2 1\n"
    "3\n"
    "3 2 1 0\n"
    "1 1\n"
    "2 3 0\n"
    "c a comment between the scopes and the tables\n"
    "12\n"
    " 1 2 3 4 5 6\n"
    " 7 8 9 1e1 1.1E+1 12.0\n"
    "3\n"
    " 0.000 3.41627 1e-300\n"
    "2   0.25\n"
    "     4e0\n";

const double kMarkovF0[12] = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12};
const double kMarkovF1[3] = {0.0, 3.41627, 1e-300};
const double kMarkovF2[2] = {0.25, 4.0};

using test_support::for_each_state;

TEST(UaiModel, MarkovUnsortedScopeMatchesTheTableAtEveryState) {
  const UaiModel m = model_from(kMarkov);
  EXPECT_EQ(m.type, "MARKOV");
  ASSERT_EQ(m.graph.num_vars(), 4u);
  EXPECT_EQ(m.graph.cards(), (std::vector<int>{2, 3, 2, 1}));
  ASSERT_EQ(m.graph.num_factors(), 3u);
  int states = 0;
  for_each_state(m.graph.cards(), [&](const std::vector<int>& x) {
    ++states;
    const double f0 = kMarkovF0[(x[2] * 3 + x[1]) * 2 + x[0]];
    const double f1 = kMarkovF1[x[1]];
    const double f2 = kMarkovF2[x[3] * 2 + x[0]];
    // The reader stores std::log of the parsed double: the same computation gives the same bits.
    EXPECT_EQ(m.graph.factor(0).log_value_at(x), std::log(f0));
    EXPECT_EQ(m.graph.factor(1).log_value_at(x), std::log(f1));
    EXPECT_EQ(m.graph.factor(2).log_value_at(x), std::log(f2));
    EXPECT_EQ(m.graph.log_score(x), std::log(f0) + std::log(f1) + std::log(f2));
  });
  EXPECT_EQ(states, 12);
  // Factors keep the file order and their variables.
  EXPECT_EQ(m.graph.factor(0).scope().size(), 3u);
  EXPECT_EQ(m.graph.factor(1).scope().size(), 1u);
  EXPECT_EQ(m.graph.factor(2).scope().size(), 2u);
  EXPECT_TRUE(m.graph.factor(2).scope().contains(3));
}

TEST(UaiModel, BayesReadsTheSameWayAndIsNotNormalised) {
  // Child last: P(x1 | x2, x0) with scope (2 0 1), index (x2*2 + x0)*2 + x1. The second table is
  // deliberately not normalised (BAYES files in the wild are not always, e.g. pedigree1).
  const std::string text =
      "BAYES 3 2 2 2 3\n"
      "1 0  1 2  3 2 0 1\n"
      "2 0.3 0.7\n"
      "2 5 5\n"
      "8 0.1 0.9  0.2 0.8  0.3 0.7  0.4 0.6\n";
  const UaiModel m = model_from(text);
  EXPECT_EQ(m.type, "BAYES");
  ASSERT_EQ(m.graph.num_factors(), 3u);
  const double cpt[8] = {0.1, 0.9, 0.2, 0.8, 0.3, 0.7, 0.4, 0.6};
  const double p0[2] = {0.3, 0.7};
  for_each_state(m.graph.cards(), [&](const std::vector<int>& x) {
    EXPECT_EQ(m.graph.factor(0).log_value_at(x), std::log(p0[x[0]]));
    EXPECT_EQ(m.graph.factor(1).log_value_at(x), std::log(5.0));
    EXPECT_EQ(m.graph.factor(2).log_value_at(x), std::log(cpt[(x[2] * 2 + x[0]) * 2 + x[1]]));
  });
}

TEST(UaiModel, TinyDenormalAndUnderflowingValues) {
  // 4.9e-324 is the smallest denormal; 1e-400 underflows a double and reads as zero.
  const UaiModel m = model_from("MARKOV 1 3 1 1 0 3 4.9e-324 1e-400 +2.5");
  const auto& f = m.graph.factor(0);
  EXPECT_EQ(f[0], std::log(4.9e-324));
  EXPECT_TRUE(std::isfinite(f[0]));
  EXPECT_EQ(f[1], -INFINITY);
  EXPECT_EQ(f[2], std::log(2.5));
}

TEST(UaiModel, CrLfLineEndsAndLowerCaseHeader) {
  const UaiModel m = model_from("markov\r\n1\r\n2\r\n1\r\n1 0\r\n2 1 3\r\n");
  EXPECT_EQ(m.type, "MARKOV");
  EXPECT_EQ(m.graph.factor(0)[1], std::log(3.0));
}

TEST(UaiModel, ConstantFactorAndEmptyModel) {
  const UaiModel m = model_from("MARKOV 1 2 2  0  1 0  1 7  2 1 1");
  ASSERT_EQ(m.graph.num_factors(), 2u);
  EXPECT_TRUE(m.graph.factor(0).scope().empty());
  EXPECT_EQ(m.graph.factor(0)[0], std::log(7.0));
  const UaiModel empty = model_from("MARKOV 0 0");
  EXPECT_EQ(empty.graph.num_vars(), 0u);
}

TEST(UaiModel, WriteThenReadGivesTheSameModel) {
  const UaiModel m = model_from(kMarkov);
  for (const char* type : {"MARKOV", "BAYES"}) {
    std::ostringstream out;
    write_uai_model(out, m.graph, type);
    const UaiModel back = model_from(out.str(), "written.uai");
    EXPECT_EQ(back.type, type);
    EXPECT_EQ(back.graph.cards(), m.graph.cards());
    ASSERT_EQ(back.graph.num_factors(), m.graph.num_factors());
    for (std::size_t f = 0; f < m.graph.num_factors(); ++f) {
      ASSERT_EQ(back.graph.factor(f).scope(), m.graph.factor(f).scope());
      for (std::size_t i = 0; i < m.graph.factor(f).size(); ++i) {
        const double a = m.graph.factor(f)[i], b = back.graph.factor(f)[i];
        if (a == -INFINITY) {
          EXPECT_EQ(b, -INFINITY);
        } else {
          // exp then log again: a few ulps of |log value| (at most ~690 here).
          EXPECT_NEAR(a, b, 1e-12 * std::max(1.0, std::abs(a)));
        }
      }
    }
  }
  std::ostringstream out;
  EXPECT_THROW(write_uai_model(out, m.graph, "MRF"), Error);
}

TEST(UaiModel, PathVersionsReadAndWriteFiles) {
  const auto dir = test_support::temp_dir("uai-model");
  const UaiModel m = model_from(kMarkov);
  write_uai_model(dir / "m.uai", m.graph);
  const UaiModel back = read_uai_model(dir / "m.uai");
  EXPECT_EQ(back.graph.cards(), m.graph.cards());
  try {
    read_uai_model(dir / "missing.uai");
    ADD_FAILURE() << "reading a missing file should throw";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("missing.uai"), std::string::npos);
  }
  std::filesystem::remove_all(dir);
}

// ---- one test per validation rule (file name and line checked in each) ----------------------

TEST(UaiModelErrors, HeaderWord) {
  expect_model_error("\n\nMARKOF 1 2 0", 3, {"MARKOV or BAYES", "MARKOF"});
  expect_model_error("2 2 2 0", 1, {"MARKOV or BAYES"});
  expect_model_error("", 1, {"ends early", "header"});
}

TEST(UaiModelErrors, Counts) {
  expect_model_error("MARKOV\nthree\n", 2, {"number of variables", "three"});
  expect_model_error("MARKOV\n-1\n", 2, {"number of variables", "-1"});
  expect_model_error("MARKOV\n2\n2 0\n0\n", 3, {"domain size of variable 1", "0"});
  expect_model_error("MARKOV\n2\n2 2.5\n0\n", 3, {"domain size of variable 1", "2.5"});
  expect_model_error("MARKOV\n1\n2\nx\n", 4, {"number of factors"});
  expect_model_error("MARKOV\n1\n2\n1\n3 0 0 0\n", 5, {"scope of factor 0", "3", "0..1"});
}

TEST(UaiModelErrors, ScopeVariableOutOfRange) {
  expect_model_error("MARKOV\n2\n2 2\n2\n1 0\n2 0 2\n2 1 1\n4 1 1 1 1\n", 6,
                     {"factor 1", "variable 1 of the scope", "2", "0..1"});
  expect_model_error("MARKOV\n2\n2 2\n1\n1 -1\n", 5, {"factor 0", "-1"});
}

TEST(UaiModelErrors, RepeatedScopeVariable) {
  expect_model_error("MARKOV\n3\n2 2 2\n1\n3 0 2 0\n", 5, {"factor 0", "variable 0 twice"});
}

TEST(UaiModelErrors, TableCountNamesFactorScopeAndBothNumbers) {
  // Factor 1 over (2 0) has 3x2 = 6 states but its table says 5.
  expect_model_error("MARKOV\n3\n2 2 3\n2\n1 0\n2 2 0\n2 1 1\n\n5\n1 1 1 1 1\n", 9,
                     {"factor 1 (of 2)", "scope (2 0)", "3x2", "needs 6", "says 5"});
}

TEST(UaiModelErrors, BadValues) {
  const std::string head = "MARKOV\n1\n3\n1\n1 0\n3\n";
  expect_model_error(head + "1 -0.5 1\n", 7, {"table entry 1 of factor 0", "-0.5", "non-negative"});
  expect_model_error(head + "1 1\nnan\n", 8, {"table entry 2", "nan"});
  expect_model_error(head + "inf 1 1\n", 7, {"table entry 0", "inf"});
  expect_model_error(head + "1 0.5x 1\n", 7, {"table entry 1", "0.5x"});
  expect_model_error(head + "1 1e999 1\n", 7, {"table entry 1", "too large"});
  // Control bytes are escaped, so the message stays one printable line.
  expect_model_error(head + "1 1\x01\n 1\n", 7, {"\\x01"});
}

TEST(UaiModelErrors, TruncatedFile) {
  expect_model_error("MARKOV\n1\n3\n1\n1 0\n3\n1 2\n", 7,
                     {"ends early", "table entry 2 of factor 0"});
  expect_model_error("MARKOV\n2\n2 2\n2\n1 0\n", 5, {"ends early", "scope of factor 1"});
  expect_model_error("MARKOV\n2\n2", 3, {"ends early", "domain size of variable 1"});
}

TEST(UaiModelErrors, TrailingGarbage) {
  expect_model_error("MARKOV\n1\n2\n1\n1 0\n2 1 1\n\n0.5\n", 8,
                     {"unexpected '0.5'", "after the last table"});
}

// Issue 14: the libDAI reader's budget held per table; the UAI reader had none but 2^50 entries
// per table. The tables together now get the model budget (1 GiB by default), checked after the
// scopes and before any table is allocated, naming the factor that goes beyond it.
TEST(UaiModelBudget, TablesTogetherAreCheckedBeforeAnyIsAllocated) {
  // Two tables of 2^27 entries: each is exactly 1 GiB of doubles, both together are not.
  try {
    model_from("MARKOV\n2\n134217728 134217728\n2\n1 0\n1 1\n", "two.uai");
    FAIL() << "expected MemoryBudgetError";
  } catch (const MemoryBudgetError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("two.uai:6: factor 1 (of 2)"), std::string::npos) << what;
    EXPECT_NE(what.find("budget of 1073741824 bytes"), std::string::npos) << what;
  }
  // One table of 2^27 x 2^27 entries, whose product overflows nothing on the way to the error.
  EXPECT_THROW(model_from("MARKOV\n2\n134217728 134217728\n1\n2 0 1\n"), MemoryBudgetError);
  // The caller's budget, exactly at it allowed: tables of 2 x 3 and 3 entries are 72 bytes.
  const std::string text = "MARKOV\n2\n2 3\n2\n2 0 1\n1 1\n6\n1 2 3 4 5 6\n3\n1 0 2\n";
  std::istringstream at(text), below(text);
  const UaiModel model = read_uai_model_from(at, "at.uai", 72);
  EXPECT_DOUBLE_EQ(model.graph.factor(0)[5], std::log(6.0));
  EXPECT_EQ(model.graph.factor(1)[1], -INFINITY);
  EXPECT_THROW(read_uai_model_from(below, "below.uai", 71), MemoryBudgetError);
}

// ---- evidence ---------------------------------------------------------------------------------

class UaiEvidence : public ::testing::Test {
 protected:
  FactorGraph graph = model_from(kMarkov).graph;  // cards 2 3 2 1
};

TEST_F(UaiEvidence, ThreeDialectsGiveTheSameEvidence) {
  const std::vector<std::string> texts = {
      "3 1 2 0 1 3 0",               // UAI 2014: one line
      "3 1 2 0 1 3 0\n",             // the same with a line end
      "3\n1 2 0 1 3 0\n",            // UAI 2006/2008: k, then the pairs
      "3\n1 2\n0 1\n3 0\n",          // 2008 with one pair per line (a token stream)
      "1\n3 1 2 0 1 3 0\n",          // UAI 2010/PIC2011: one sample
      "c comment\n3 1 2\n 0 1 3 0",  // 2014 split over lines, with a comment
  };
  for (const auto& text : texts) {
    const auto samples = evidence_from(text, graph);
    ASSERT_EQ(samples.size(), 1u) << text;
    EXPECT_EQ(samples[0].hard(), (std::map<int, int>{{0, 1}, {1, 2}, {3, 0}})) << text;
    EXPECT_TRUE(samples[0].soft().empty());
  }
}

TEST_F(UaiEvidence, SeveralSamplesAndNoEvidence) {
  const auto samples = evidence_from("3\n1 1 2\n0\n2 0 1 2 1\n", graph);
  ASSERT_EQ(samples.size(), 3u);
  EXPECT_EQ(samples[0].hard(), (std::map<int, int>{{1, 2}}));
  EXPECT_TRUE(samples[1].empty());
  EXPECT_EQ(samples[2].hard(), (std::map<int, int>{{0, 1}, {2, 1}}));

  for (const char* none : {"0", "0\n", "\n0\n\n"}) {
    const auto s = evidence_from(none, graph);
    ASSERT_EQ(s.size(), 1u);
    EXPECT_TRUE(s[0].empty());
  }
  // One sample with no evidence, in the 2010 dialect.
  const auto one = evidence_from("1\n0\n", graph);
  ASSERT_EQ(one.size(), 1u);
  EXPECT_TRUE(one[0].empty());
  // The same variable twice with the same value is harmless.
  EXPECT_EQ(evidence_from("2 1 1 1 1", graph)[0].hard(), (std::map<int, int>{{1, 1}}));
}

TEST_F(UaiEvidence, WriteThenRead) {
  Evidence e;
  e.observe(2, 1);
  e.observe(0, 0);
  std::ostringstream out;
  write_uai_evidence(out, e);
  EXPECT_EQ(out.str(), "2 0 0 2 1\n");
  EXPECT_EQ(evidence_from(out.str(), graph)[0].hard(), e.hard());
  const double likelihood[2] = {0.5, 1.0};
  e.set_likelihood(0, likelihood);
  EXPECT_THROW(write_uai_evidence(out, e), UnsupportedError);
}

TEST_F(UaiEvidence, Errors) {
  const auto bad = [&](const std::string& text, std::size_t line,
                       std::initializer_list<std::string> fragments) {
    expect_parse_error([&] { evidence_from(text, graph, "bad.evid"); }, "bad.evid", line,
                       fragments);
  };
  bad("2\n0 1\n4 0\n", 3, {"variable 4", "4 variables"});
  bad("1 -1 0", 1, {"variable of evidence pair 0", "-1"});
  bad("1\n1 3\n", 2, {"variable 1 to 3", "3 values"});
  bad("2 1 1\n1 2", 2, {"variable 1", "observed twice", "1", "2"});
  bad("3\n1 1 2\n1 0 1\n2 0 0 0 1\n", 4, {"variable 0", "observed twice", "sample 2"});
  bad("3 0 1 1", 1, {"ends early"});
  bad("1\n0 1\n2\n", 3, {"unexpected '2'"});
  bad("", 1, {"empty"});
  bad("c only a comment\n", 1, {"empty"});
  bad("1 0 x", 1, {"value of variable 0", "'x'"});
  bad("2\n1 1 1\n", 2, {"ends early", "sample 1"});
}

// ---- results ----------------------------------------------------------------------------------

InferenceResult sum_result() {
  InferenceResult r;
  r.semiring = Semiring::Sum;
  r.log_z = 3.0 * std::numbers::ln10 + 0.123456789;  // any value: it must round-trip
  r.beliefs = {{0.25, 0.75}, {1.0 / 3, 1.0 / 3, 1.0 / 3}, {1.0}};
  return r;
}

TEST(UaiResult, WriteThenReadEachTask) {
  const InferenceResult sum = sum_result();
  std::ostringstream pr, mar, map;
  write_uai_result(pr, UaiTask::PR, sum);
  write_uai_result(mar, UaiTask::MAR, sum);
  InferenceResult max;
  max.semiring = Semiring::Max;
  max.map = {1, 0, 2, 0};
  max.beliefs.resize(4, {1.0});
  write_uai_result(map, UaiTask::MAP, max);

  EXPECT_EQ(pr.str().substr(0, 3), "PR\n");
  EXPECT_EQ(map.str(), "MAP\n4 1 0 2 0\n");
  const UaiResult rp = result_from(pr.str());
  ASSERT_EQ(rp.task, UaiTask::PR);
  ASSERT_EQ(rp.solutions.size(), 1u);
  EXPECT_EQ(rp.solutions[0].log10_z, sum.log_z / std::numbers::ln10);  // exact: shortest round trip

  const UaiResult rm = result_from(mar.str());
  ASSERT_EQ(rm.task, UaiTask::MAR);
  ASSERT_EQ(rm.solutions.size(), 1u);
  EXPECT_EQ(rm.solutions[0].marginals, sum.beliefs);

  const UaiResult ra = result_from(map.str());
  ASSERT_EQ(ra.task, UaiTask::MAP);
  EXPECT_EQ(ra.solutions[0].assignment, max.map);
}

TEST(UaiResult, PathVersionWritesAtomically) {
  const auto dir = test_support::temp_dir("uai-result");
  write_uai_result(dir / "x.uai.MAR", UaiTask::MAR, sum_result());
  EXPECT_EQ(read_uai_result(dir / "x.uai.MAR").solutions[0].marginals, sum_result().beliefs);
  // A result that cannot be written leaves no file behind.
  InferenceResult nan = sum_result();
  nan.log_z = NAN;
  EXPECT_THROW(write_uai_result(dir / "y.uai.PR", UaiTask::PR, nan), Error);
  EXPECT_FALSE(std::filesystem::exists(dir / "y.uai.PR"));
  std::size_t files = 0;
  for ([[maybe_unused]] const auto& entry : std::filesystem::directory_iterator(dir)) ++files;
  EXPECT_EQ(files, 1u);
  std::filesystem::remove_all(dir);
}

TEST(UaiResult, PrIsLog10NotLn) {
  InferenceResult r;
  r.log_z = std::log(1000.0);
  std::ostringstream out;
  write_uai_result(out, UaiTask::PR, r);
  EXPECT_NEAR(result_from(out.str()).solutions[0].log10_z, 3.0, 1e-15);
  // Z = 0 (impossible evidence) is log10 Z = -inf, which reads back.
  r.log_z = -INFINITY;
  std::ostringstream zero;
  write_uai_result(zero, UaiTask::PR, r);
  EXPECT_EQ(result_from(zero.str()).solutions[0].log10_z, -INFINITY);
}

TEST(UaiResult, WritingChecksTheAnswerFitsTheTask) {
  std::ostringstream out;
  InferenceResult max;
  max.semiring = Semiring::Max;
  max.map = {0};
  EXPECT_THROW(write_uai_result(out, UaiTask::MAR, max), Error);
  EXPECT_THROW(write_uai_result(out, UaiTask::PR, max), Error);
  EXPECT_THROW(write_uai_result(out, UaiTask::MAP, sum_result()), Error);
  InferenceResult inf = sum_result();
  inf.log_z = INFINITY;
  EXPECT_THROW(write_uai_result(out, UaiTask::PR, inf), Error);
  InferenceResult neg = sum_result();
  neg.beliefs[0][0] = -0.1;
  EXPECT_THROW(write_uai_result(out, UaiTask::MAR, neg), Error);
}

TEST(UaiResult, LastBeginBlockMpeAndSampleCounts) {
  const UaiResult last =
      result_from("MAR\n1 2 0.5 0.5\n-BEGIN-\n1 2 0.1 0.9\n-BEGIN-\n1 2 0.25 0.75\n");
  ASSERT_EQ(last.solutions.size(), 1u);
  EXPECT_EQ(last.solutions[0].marginals, (std::vector<std::vector<double>>{{0.25, 0.75}}));

  const UaiResult mpe = result_from("MPE\n3 0 1 0\n");
  EXPECT_EQ(mpe.task, UaiTask::MAP);
  EXPECT_EQ(mpe.solutions[0].assignment, (std::vector<int>{0, 1, 0}));

  // UAI 2010/PIC2011: task, then per improvement -BEGIN-, the sample count, one line per sample.
  const UaiResult pr = result_from("PR\n-BEGIN-\n2\n-1.5\n-2.5\n-BEGIN-\n2\n-1.25\n-2.25\n");
  ASSERT_EQ(pr.solutions.size(), 2u);
  EXPECT_EQ(pr.solutions[0].log10_z, -1.25);
  EXPECT_EQ(pr.solutions[1].log10_z, -2.25);
  const UaiResult mar = result_from("MAR\n-BEGIN-\n1\n2 2 0.5 0.5 1 1\n");
  ASSERT_EQ(mar.solutions.size(), 1u);
  EXPECT_EQ(mar.solutions[0].marginals, (std::vector<std::vector<double>>{{0.5, 0.5}, {1.0}}));
  const UaiResult map = result_from("MPE\n2\n2 0 1\n2 1 1\n");
  ASSERT_EQ(map.solutions.size(), 2u);
  EXPECT_EQ(map.solutions[1].assignment, (std::vector<int>{1, 1}));

  EXPECT_EQ(uai_task_name(UaiTask::MAR), "MAR");
  EXPECT_EQ(uai_task_from_name("MPE"), UaiTask::MAP);
  EXPECT_EQ(uai_task_from_name("MMAP"), std::nullopt);
}

TEST(UaiResult, Errors) {
  const auto bad = [](const std::string& text, std::size_t line,
                      std::initializer_list<std::string> fragments) {
    expect_parse_error([&] { result_from(text, "bad.res"); }, "bad.res", line, fragments);
  };
  bad("", 1, {"empty"});
  bad("\nMMAP\n1 0 1\n", 2, {"task name", "MMAP"});
  bad("PR\n", 1, {"no solution"});
  bad("MAR\n1 2 0.5 0.5\n-BEGIN-\n", 3, {"no solution after the last -BEGIN-"});
  bad("PR\nnan\n", 2, {"log10 Z", "nan"});
  bad("PR\n-1.5 2\n", 2, {"unexpected '2'"});
  bad("MAR\n2 2 0.5 0.5\n2 -0.5 1.5\n", 3, {"marginal 0 of variable 1", "-0.5"});
  bad("MAR\n2 2 0.5 0.5\n2 0.5\n", 3, {"ends early", "marginal 1 of variable 1"});
  bad("MAR\n1 0\n", 2, {"domain size of variable 0"});
  bad("MAR\n2 0 1\n", 2, {"domain size of variable 0"});
  bad("MAR\n1\n2 2 0.5 0.5 2\n", 3, {"ends early", "marginal 0 of variable 1 of sample 0"});
  bad("MAP\n3 0 1 -1\n", 2, {"state of variable 2", "-1"});
  bad("MAP\n3 0 1 0.5\n", 2, {"state of variable 2", "0.5"});
}

// ---- truncation and corruption: parse or throw pgm::Error, never crash --------------------

// Every token start (the file cut just before a token) and every byte boundary.
template <class Parse>
void check_truncations(const std::string& text, Parse parse, bool every_token_needed) {
  for (std::size_t cut = 0; cut < text.size(); ++cut) {
    const bool token_start = cut == 0 || (std::isspace(static_cast<unsigned char>(text[cut - 1])) &&
                                          !std::isspace(static_cast<unsigned char>(text[cut])));
    try {
      parse(text.substr(0, cut));
      // Dropping a whole token from these files must be noticed.
      if (every_token_needed && token_start) ADD_FAILURE() << "accepted a file cut at byte " << cut;
    } catch (const Error&) {
    }
  }
}

template <class Parse>
void check_corruptions(const std::string& text, Parse parse, unsigned seed) {
  std::mt19937 rng(seed);
  const std::string alphabet = "0123456789-+.eE xnaifc#\n\t\r\x01\xff";
  for (int round = 0; round < 1000; ++round) {
    std::string corrupt = text;
    const int flips = 1 + static_cast<int>(rng() % 3);
    for (int k = 0; k < flips; ++k)
      corrupt[rng() % corrupt.size()] = alphabet[rng() % alphabet.size()];
    try {
      parse(corrupt);
    } catch (const Error&) {
    }
  }
}

TEST(UaiFuzz, TruncatedAndCorruptedFilesParseOrThrow) {
  const FactorGraph graph = model_from(kMarkov).graph;
  const auto model = [](const std::string& t) { model_from(t); };
  const auto evid = [&](const std::string& t) { evidence_from(t, graph); };
  const auto result = [](const std::string& t) { result_from(t); };
  check_truncations(kMarkov, model, true);
  check_corruptions(kMarkov, model, 1);
  const std::string bayes =
      "BAYES 3 2 2 2 3\n1 0\n1 2\n3 2 0 1\n2 0.3 0.7\n2 5 5\n8 0.1 0.9 0.2 0.8 0.3 0.7 0.4 0.6\n";
  check_truncations(bayes, model, true);
  check_corruptions(bayes, model, 2);
  for (const std::string ev : {"3 1 2 0 1 3 0\n", "2\n1 1 2\n2 0 1 2 1\n", "3\n1 2 0 1 3 0\n"}) {
    check_truncations(ev, evid, false);
    check_corruptions(ev, evid, 3);
  }
  for (const std::string res :
       {"MAR\n3 2 0.25 0.75 3 0.2 0.3 0.5 1 1\n", "PR\n-BEGIN-\n2\n-1.5\n-2.5\n",
        "MPE\n4 0 1 1 0\n-BEGIN-\n4 1 1 1 0\n"}) {
    check_truncations(res, result, false);
    check_corruptions(res, result, 4);
  }
}

}  // namespace
