// libDAI .fg files: a hand-checked model with sparse entries and non-contiguous labels, the
// first-fastest table order against the UAI last-fastest order, round trips and bad input.

#include "pgm/io/libdai_fg.hpp"

#include <gtest/gtest.h>

#include "enumerate.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>
#include <sstream>
#include <string>

#include "pgm/error.hpp"
#include "pgm/io/uai.hpp"
#include "test_support.hpp"

using namespace pgm;

namespace {

FactorGraph fg_from(const std::string& text, const std::string& name = "inline.fg") {
  std::istringstream in(text);
  return read_libdai_fg_from(in, name);
}

// Labels 7, 2, 5 (cards 2, 3, 2) become variables 0 (label 2), 1 (label 5), 2 (label 7).
// Factor 0 lists its variables as (7 2 5), first fastest: index = x7 + 2*(x2 + 3*x5); only four
// of its twelve entries are given. Factor 1 is over label 2 alone, with entry 1 missing.
const std::string kFg =
    "# a comment line\n"
    "# and another\n"
    "2\n"
    "\n"
    "3\n"
    "7 2 5\n"
    "2 3 2\n"
    "4\n"
    "0 1.5\n"
    "5\t2\n"
    "11   0.25\n"
    "7 1e-3\n"
    "\n"
    "# a comment between factors\n"
    "1\n"
    "2\n"
    "3\n"
    "2\n"
    "0 4\n"
    "2 0.5\n";

using test_support::for_each_state;

TEST(LibdaiFg, SparseEntriesLabelsAndFirstFastestOrder) {
  const FactorGraph g = fg_from(kFg);
  ASSERT_EQ(g.num_vars(), 3u);
  EXPECT_EQ(g.cards(), (std::vector<int>{3, 2, 2}));
  EXPECT_EQ(g.name(0), "2");
  EXPECT_EQ(g.name(1), "5");
  EXPECT_EQ(g.name(2), "7");
  ASSERT_EQ(g.num_factors(), 2u);
  const std::map<int, double> f0 = {{0, 1.5}, {5, 2.0}, {11, 0.25}, {7, 1e-3}};
  const std::map<int, double> f1 = {{0, 4.0}, {2, 0.5}};
  const auto log_of = [](const std::map<int, double>& table, int index) {
    auto it = table.find(index);
    return it == table.end() ? -INFINITY : std::log(it->second);
  };
  for_each_state(g.cards(), [&](const std::vector<int>& x) {
    const int x2 = x[0], x5 = x[1], x7 = x[2];
    EXPECT_EQ(g.factor(0).log_value_at(x), log_of(f0, x7 + 2 * (x2 + 3 * x5)));
    EXPECT_EQ(g.factor(1).log_value_at(x), log_of(f1, x2));
  });
}

TEST(LibdaiFg, SameModelAsTheUaiFileWithReversedOrder) {
  // One pairwise table over variables 0 (card 2) and 1 (card 3): .fg lists x0 fastest, UAI x1.
  const std::string fg = "1\n\n2\n0 1\n2 3\n6\n0 1\n1 2\n2 3\n3 4\n4 5\n5 6\n";
  const std::string uai = "MARKOV 2 2 3 1 2 0 1 6  1 3 5  2 4 6";
  std::istringstream in(uai);
  const FactorGraph a = fg_from(fg);
  const FactorGraph b = read_uai_model_from(in, "inline.uai").graph;
  ASSERT_EQ(a.cards(), b.cards());
  for_each_state(a.cards(), [&](const std::vector<int>& x) {
    EXPECT_EQ(a.log_score(x), b.log_score(x));
    EXPECT_EQ(a.log_score(x), std::log(1.0 + x[0] + 2 * x[1]));
  });
}

void expect_same_model(const FactorGraph& a, const FactorGraph& b) {
  ASSERT_EQ(a.cards(), b.cards());
  ASSERT_EQ(a.num_factors(), b.num_factors());
  for (std::size_t v = 0; v < a.num_vars(); ++v) EXPECT_EQ(a.name(int(v)), b.name(int(v)));
  for (std::size_t f = 0; f < a.num_factors(); ++f) {
    ASSERT_EQ(a.factor(f).scope(), b.factor(f).scope());
    for (std::size_t i = 0; i < a.factor(f).size(); ++i) {
      const double x = a.factor(f)[i], y = b.factor(f)[i];
      if (x == -INFINITY)
        EXPECT_EQ(y, -INFINITY);
      else
        EXPECT_NEAR(x, y, 1e-12 * std::max(1.0, std::abs(x)));  // exp, print, log: a few ulps
    }
  }
}

TEST(LibdaiFg, WriteThenReadKeepsLabelsAndZeros) {
  const FactorGraph g = fg_from(kFg);
  std::ostringstream out;
  write_libdai_fg(out, g);
  const FactorGraph back = fg_from(out.str(), "written.fg");
  expect_same_model(g, back);
  // Only the non-zero entries are written: a comment, the factor count, five header lines per
  // factor (blank, k, labels, cards, count) and 4 + 2 entry lines.
  const std::string text = out.str();
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 2 + 5 * 2 + 6) << text;
}

TEST(LibdaiFg, WritingFallsBackToIndicesWithoutIntegerNames) {
  std::istringstream in("MARKOV 3 2 3 2 2 2 0 1 2 2 0 6 1 2 3 4 5 6 4 0.5 0 2 1");
  FactorGraph g = read_uai_model_from(in, "inline.uai").graph;
  g.set_name(1, "b");  // not a number: every label becomes the variable index
  std::ostringstream out;
  write_libdai_fg(out, g);
  const FactorGraph back = fg_from(out.str());
  ASSERT_EQ(back.cards(), g.cards());
  for (int v = 0; v < 3; ++v) EXPECT_EQ(back.name(v), std::to_string(v));
  for_each_state(g.cards(), [&](const std::vector<int>& x) {
    if (g.log_score(x) == -INFINITY)
      EXPECT_EQ(back.log_score(x), -INFINITY);
    else
      EXPECT_NEAR(back.log_score(x), g.log_score(x), 1e-12);
  });
  // Two variables with the same numeric name cannot both be that label either.
  g.set_name(0, "4");
  g.set_name(1, "4");
  g.set_name(2, "9");
  std::ostringstream dup;
  write_libdai_fg(dup, g);
  EXPECT_EQ(fg_from(dup.str()).name(2), "2");
}

TEST(LibdaiFg, PathVersionsAndEmptyGraph) {
  const auto dir = test_support::temp_dir("libdai-fg");
  const FactorGraph g = fg_from(kFg);
  write_libdai_fg(dir / "g.fg", g);
  expect_same_model(g, read_libdai_fg(dir / "g.fg"));
  EXPECT_THROW(read_libdai_fg(dir / "none.fg"), Error);
  EXPECT_EQ(fg_from("0\n").num_vars(), 0u);
  std::filesystem::remove_all(dir);
}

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
  }
}

void expect_fg_error(const std::string& text, std::size_t line,
                     std::initializer_list<std::string> fragments) {
  expect_parse_error([&] { fg_from(text, "bad.fg"); }, "bad.fg", line, fragments);
}

TEST(LibdaiFgErrors, EveryRule) {
  // A label with two different cardinalities names both factors and the earlier line.
  expect_fg_error("2\n\n1\n4\n2\n0\n\n1\n4\n3\n0\n", 10,
                  {"factor 1", "label 4", "3 states", "factor 0", "line 5", "gives it 2"});
  expect_fg_error("1\n\n2\n0 1\n2 2\n1\n4 1.0\n", 7, {"index of entry 0", "4", "0..3"});
  expect_fg_error("1\n\n2\n0 1\n2 2\n2\n0 1\n1 -2\n", 8,
                  {"value of entry 1", "-2", "non-negative"});
  expect_fg_error("1\n\n1\n0\n2\n1\n0 nan\n", 7, {"value of entry 0", "nan"});
  expect_fg_error("1\n\n2\n0 1\n2 2\n2\n3 1\n3 2\n", 8, {"index 3 twice"});
  expect_fg_error("1\n\n2\n3 3\n2 2\n0\n", 4, {"label 3 twice"});
  expect_fg_error("1\n\n1\n-3\n2\n0\n", 4, {"label 0", "-3"});
  expect_fg_error("1\n\n1\n0\n0\n0\n", 5, {"domain size of label 0", "0"});
  expect_fg_error("1\n\n1\n0\n2\n3\n", 6, {"listed entries", "3", "0..2"});
  expect_fg_error("# only a comment\n", 1, {"ends early", "number of factors"});
  expect_fg_error("2\n\n1\n0\n2\n1\n0 1\n", 7, {"ends early", "factor 1"});
  expect_fg_error("1\n\n1\n0\n2\n1\n0 1\n\n7\n", 9, {"unexpected '7'", "after the last factor"});
  expect_fg_error("one\n", 1, {"number of factors", "one"});
}

// Issue 14, found by libFuzzer: 30 bytes declaring one factor of 2 x 2 x 777 x 77748 states
// (241.6 million entries, 1.9 GB) made the reader build the table and copy it (3.9 GB), and the
// budget held per table: three factors of 2^27 states in 52 bytes reached 4.4 GB. Now the
// tables together get the model budget (1 GiB by default), checked before anything is allocated.
TEST(LibdaiFgBudget, RefusesModelsBeyondTheBudgetBeforeAllocating) {
  const auto start = std::chrono::steady_clock::now();
  const std::string one_factor = "\n1\n4 22\n1\n2\n0 2\n2\n777\n77748\n0\n";
  ASSERT_EQ(one_factor.size(), 30u);
  try {
    fg_from(one_factor, "fuzzed.fg");
    FAIL() << "expected MemoryBudgetError";
  } catch (const MemoryBudgetError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("fuzzed.fg:"), std::string::npos) << what;
    EXPECT_NE(what.find("factor 0 (of 1)"), std::string::npos) << what;
    EXPECT_NE(what.find("budget of 1073741824 bytes"), std::string::npos) << what;
  }
  // 2^27 states is exactly 1 GiB of doubles: the first table fits, the second does not.
  const std::string three_factors =
      "3\n1\n0\n134217728\n0\n1\n1\n134217728\n0\n1\n2\n134217728\n0\n";
  try {
    fg_from(three_factors, "three.fg");
    FAIL() << "expected MemoryBudgetError";
  } catch (const MemoryBudgetError& e) {
    EXPECT_NE(std::string(e.what()).find("three.fg:8: factor 1 (of 3)"), std::string::npos)
        << e.what();
  }
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 5.0);
}

TEST(LibdaiFgBudget, TheBudgetIsTheCallersAndExactlyAtItIsAllowed) {
  // Tables of 2 x 3 and 3 entries: 9 doubles, 72 bytes.
  const std::string text = "2\n2\n0 1\n2 3\n1\n0 1\n1\n1\n3\n1\n2 0.5\n";
  std::istringstream at(text), below(text);
  const FactorGraph graph = read_libdai_fg_from(at, "at.fg", 72);
  EXPECT_EQ(graph.factor(0).size() + graph.factor(1).size(), 9u);
  EXPECT_DOUBLE_EQ(graph.factor(0)[0], 0.0);
  EXPECT_EQ(graph.factor(0)[1], -INFINITY);
  EXPECT_THROW(read_libdai_fg_from(below, "below.fg", 71), MemoryBudgetError);
}

TEST(LibdaiFgFuzz, TruncatedAndCorruptedFilesParseOrThrow) {
  for (std::size_t cut = 0; cut < kFg.size(); ++cut) {
    try {
      fg_from(kFg.substr(0, cut));
    } catch (const Error&) {
    }
  }
  // Dropping any whole token (cutting just before it) leaves the file incomplete.
  for (std::size_t cut = 1; cut < kFg.size(); ++cut) {
    if (std::isspace(static_cast<unsigned char>(kFg[cut - 1])) &&
        !std::isspace(static_cast<unsigned char>(kFg[cut]))) {
      EXPECT_THROW(fg_from(kFg.substr(0, cut)), ParseError) << "cut at byte " << cut;
    }
  }
  std::mt19937 rng(7);
  const std::string alphabet = "0123456789-+.e #\n\t\x01\xff";
  for (int round = 0; round < 1000; ++round) {
    std::string corrupt = kFg;
    for (int k = 0, flips = 1 + int(rng() % 3); k < flips; ++k)
      corrupt[rng() % corrupt.size()] = alphabet[rng() % alphabet.size()];
    try {
      fg_from(corrupt);
    } catch (const Error&) {
    }
  }
}

}  // namespace
