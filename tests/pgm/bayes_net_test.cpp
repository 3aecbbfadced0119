// Bayesian networks: reading BAYES files with their children, checks, forward sampling, and the
// samples CSV format.

#include "pgm/learn/bayes_net.hpp"

#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <filesystem>
#include <sstream>

#include "enumerate.hpp"
#include "pgm/error.hpp"
#include "pgm/io/samples_csv.hpp"
#include "pgm/io/uai.hpp"

using namespace pgm;

namespace {

// The sprinkler network (data/demo/sprinkler.uai), each child listed last but not in id order:
// 0 = wet grass (child of sprinkler 2 and rain 3), 1 = cloudy, 2 = sprinkler and 3 = rain
// (children of cloudy).
UaiModel sprinkler() {
  return read_uai_model(std::filesystem::path(PGMREG_SOURCE_DIR) / "data/demo/sprinkler.uai");
}

UaiModel model_from(const std::string& text) {
  std::istringstream in(text);
  return read_uai_model_from(in, "test.uai");
}

// The joint distribution by enumeration: the product of the tables at every state, last
// variable fastest.
std::vector<double> joint(const FactorGraph& g) {
  std::vector<double> p;
  test_support::for_each_state(
      g.cards(), [&](const std::vector<int>& x) { p.push_back(std::exp(g.log_score(x))); });
  return p;
}

std::size_t joint_index(const FactorGraph& g, const std::vector<int>& x) {
  std::size_t i = 0;
  for (std::size_t v = 0; v < x.size(); ++v)
    i = i * std::size_t(g.card(int(v))) + std::size_t(x[v]);
  return i;
}

}  // namespace

TEST(BayesNet, ReadsEachFactorsChildFromTheListedScope) {
  const UaiModel m = sprinkler();
  ASSERT_EQ(m.scopes.size(), 4u);
  EXPECT_EQ(m.scopes[3], (std::vector<int>{2, 3, 0}));
  const BayesNet net = BayesNet::from_uai(m);
  EXPECT_EQ(net.child(3), 0);
  EXPECT_EQ(net.cpt_of(0), 3u);
  EXPECT_EQ(net.cpt_of(3), 2u);
  // Parents first: cloudy, then sprinkler and rain, then wet grass.
  EXPECT_EQ(net.topological_order(), (std::vector<int>{1, 2, 3, 0}));
  // P(wet | sprinkler on, rain off) = 0.9: the file lists the child fastest.
  EXPECT_NEAR(std::exp(net.graph().factor(3).log_value_at(std::vector<int>{1, 0, 1, 0})), 0.9,
              1e-15);
}

TEST(BayesNet, WritesChildrenLastAndReadsBackTheSameTables) {
  const BayesNet net = BayesNet::from_uai(sprinkler());
  std::ostringstream out;
  write_uai_model(out, net.to_uai());
  const UaiModel back = model_from(out.str());
  EXPECT_EQ(back.scopes, net.to_uai().scopes);
  EXPECT_EQ(back.scopes[3].back(), 0);
  const BayesNet again = BayesNet::from_uai(back);
  for (std::size_t f = 0; f < 4; ++f) {
    const auto a = net.graph().factor(f).log_values(), b = again.graph().factor(f).log_values();
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t k = 0; k < a.size(); ++k) EXPECT_EQ(a[k], b[k]) << f << " " << k;
  }
  // A scope that is no order of its factor's variables is refused.
  UaiModel wrong = net.to_uai();
  wrong.scopes[3] = {2, 3, 1};
  std::ostringstream sink;
  EXPECT_THROW(write_uai_model(sink, wrong), Error);
}

TEST(BayesNet, RefusesWhatIsNoBayesianNetwork) {
  auto expect_model_error = [](const std::string& text, const std::string& part) {
    try {
      BayesNet::from_uai(model_from(text));
      ADD_FAILURE() << "accepted: " << text;
    } catch (const ModelError& e) {
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
    }
  };
  expect_model_error("BAYES 2 2 2 2  2 1 0  2 0 1  4 0.5 0.5 0.5 0.5  4 0.5 0.5 0.5 0.5", "cycle");
  expect_model_error("BAYES 2 2 2 2  1 0  2 1 0  2 0.5 0.5  4 0.5 0.5 0.5 0.5", "child of factors");
  expect_model_error("BAYES 2 2 2 1  1 0  2 0.5 0.5", "variable 1 has no table");
  expect_model_error("BAYES 1 2 1  1 0  2 0.5 0.6", "sums to 1.1");
  expect_model_error("MARKOV 1 2 1  1 0  2 0.5 0.5", "BAYES");
}

TEST(ForwardSampling, DrawsTheJointDistribution) {
  const BayesNet net = BayesNet::from_uai(sprinkler());
  const auto p = joint(net.graph());
  constexpr std::size_t kCount = 200000;
  const auto samples = forward_sample(net, kCount, 7);
  ASSERT_EQ(samples.size(), kCount);
  std::vector<double> freq(p.size(), 0.0);
  for (const auto& x : samples) freq[joint_index(net.graph(), x)] += 1.0 / kCount;
  for (std::size_t i = 0; i < p.size(); ++i) {
    // Binomial frequencies: within 5 standard errors (a false alarm once in ~1.7 million).
    const double sigma = std::sqrt(p[i] * (1 - p[i]) / kCount);
    EXPECT_NEAR(freq[i], p[i], 5 * sigma + 1e-12) << "joint state " << i;
  }
}

TEST(ForwardSampling, DependsOnTheSeedOnlyNotOnThreads) {
  const BayesNet net = BayesNet::from_uai(sprinkler());
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  const auto one = forward_sample(net, 5000, 3);
  omp_set_num_threads(2);
  const auto two = forward_sample(net, 5000, 3);
  omp_set_num_threads(threads);
  EXPECT_EQ(one, two);
  EXPECT_NE(one, forward_sample(net, 5000, 4));
  // The first samples do not change when more are asked for, and blocks join up.
  const auto more = forward_sample(net, 6000, 3);
  EXPECT_TRUE(std::equal(one.begin(), one.end(), more.begin()));
  const auto tail = forward_sample(net, 1000, 3, 5000);
  EXPECT_TRUE(std::equal(tail.begin(), tail.end(), more.begin() + 5000));
}

TEST(SamplesCsv, RoundTripsWithMissingCells) {
  const Samples s{{2, 0, 1}, {{1, 0, -1}, {-1, -1, 2}, {0, 1, 1}}};
  std::ostringstream out;
  write_samples_csv(out, s);
  EXPECT_EQ(out.str(), "2,0,1\n1,0,\n,,2\n0,1,1\n");
  std::istringstream in(" 2 , 0,1\r\n1,0,\r\n\r\n, ,2\n0,1,1");
  const Samples back = read_samples_csv_from(in, "data.csv", {2, 3, 2});
  EXPECT_EQ(back.columns, s.columns);
  EXPECT_EQ(back.rows, s.rows);
}

TEST(SamplesCsv, BadFilesNameTheLineAndColumn) {
  auto expect_error = [](const std::string& text, const std::string& part) {
    std::istringstream in(text);
    try {
      read_samples_csv_from(in, "data.csv", {2, 3});
      ADD_FAILURE() << "accepted: " << text;
    } catch (const ParseError& e) {
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
    }
  };
  expect_error("", "data.csv:1: expected a header line");
  expect_error("0,x\n", "data.csv:1: column 2 is named 'x', not a variable index from 0 to 1");
  expect_error("0,2\n", "column 2 is named '2'");
  expect_error("1,1\n", "variable 1 names two columns");
  expect_error("0,1\n0,1\n0\n", "data.csv:3: the line has 1 cells, the header 2");
  expect_error("0,1\n0,3\n",
               "data.csv:2: column 2 (variable 1) holds '3', not a state from 0 to 2");
  expect_error("0,1\n-1,0\n", "holds '-1'");
  expect_error("0,1\n0.5,0\n", "holds '0.5'");
  EXPECT_THROW(read_samples_csv("/nonexistent/data.csv", {2}), Error);
}
