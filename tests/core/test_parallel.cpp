// The library's one thread pool: results independent of the thread count, the first exception rethrown,
// nested loops inline on the worker, and the BLAS held to one core inside jobs.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>
#include <vector>

#include "lspbd/core/parallel.hpp"
#include "lspbd/learn/lssvm.hpp"

using lspbd::in_parallel_for;
using lspbd::parallel_for;
using lspbd::parallel_threads;

namespace {
std::vector<double> squares(int threads) {
  std::vector<double> out(1000);
  parallel_for(1000, threads, [&](int i) { out[static_cast<size_t>(i)] = std::sqrt(static_cast<double>(i)) * i; });
  return out;
}
}  // namespace

TEST(Parallel, ResultsDoNotDependOnTheThreadCount) {
  const std::vector<double> one = squares(1);
  for (int threads : {0, 2, 3, 7, 64}) EXPECT_EQ(squares(threads), one) << threads << " threads";
  int calls = 0;
  parallel_for(0, 4, [&](int) { ++calls; });  // no jobs, no call
  EXPECT_EQ(calls, 0);
}

TEST(Parallel, RethrowsTheFirstExceptionAfterEveryThreadStops) {
  for (int threads : {1, 4}) {
    std::atomic<int> started{0};
    try {
      parallel_for(200, threads, [&](int i) {
        ++started;
        if (i == 5) throw std::runtime_error("job 5 failed");
        // A job that takes time, so that stopping is observable: trivial jobs let the other workers run
        // through all 200 before job 5's exception is even thrown (seen under load).
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
      });
      ADD_FAILURE() << "no exception with " << threads << " threads";
    } catch (const std::runtime_error& e) {
      EXPECT_STREQ(e.what(), "job 5 failed");
    }
    EXPECT_LT(started.load(), 200) << "the workers kept taking jobs after the failure";
  }
}

TEST(Parallel, InsideAJobNestedLoopsRunInlineOnOneThread) {
  EXPECT_FALSE(in_parallel_for());
  EXPECT_GE(parallel_threads(100, 0), 1);
  std::mutex m;
  std::vector<int> nested_threads;
  std::vector<bool> inside(8, false);
  std::vector<std::set<std::thread::id>> ids(8);
  parallel_for(8, 4, [&](int i) {
    inside[static_cast<size_t>(i)] = in_parallel_for();
    std::set<std::thread::id> seen;
    parallel_for(16, 8, [&](int) { seen.insert(std::this_thread::get_id()); });  // inline: no lock needed
    std::lock_guard<std::mutex> lock(m);
    nested_threads.push_back(parallel_threads(16, 8));
    ids[static_cast<size_t>(i)] = seen;
    EXPECT_TRUE(in_parallel_for());  // still a worker after the nested loop
  });
  EXPECT_FALSE(in_parallel_for());
  for (size_t i = 0; i < 8; ++i) {
    EXPECT_TRUE(inside[i]) << i;
    EXPECT_EQ(ids[i].size(), 1u) << "job " << i << "'s nested loop used more than its own thread";
  }
  for (int n : nested_threads) EXPECT_EQ(n, 1);
}

TEST(Parallel, TheBlasStaysOnOneCoreInsideJobs) {
  const int outside = lspbd::fit_threads();
  EXPECT_GE(outside, 1);
  std::vector<int> inside(4, 0);
  parallel_for(4, 2, [&](int i) { inside[static_cast<size_t>(i)] = lspbd::fit_threads(); });
  for (int n : inside) EXPECT_EQ(n, 1);
  EXPECT_EQ(lspbd::fit_threads(), outside);  // the process-wide setting is left alone
}

// A fit large enough for the threaded LAPACK path, made in jobs on two threads and on one: the same
// numbers, because every job takes the one-core path whatever the count.
TEST(Parallel, FitsInJobsAgreeAcrossThreadCounts) {
  Eigen::MatrixXd X(800, 2), Y(800, 1);
  for (Eigen::Index i = 0; i < 800; ++i) {
    X(i, 0) = std::sin(0.37 * static_cast<double>(i));
    X(i, 1) = std::cos(0.11 * static_cast<double>(i));
    Y(i, 0) = X(i, 0) * X(i, 1);
  }
  auto fit_all = [&](int threads) {
    std::vector<Eigen::MatrixXd> alpha(2);
    parallel_for(2, threads, [&](int k) { alpha[static_cast<size_t>(k)] = lspbd::Lssvm::fit(X, Y, {0.5 + k, 10.0}).alpha(); });
    return alpha;
  };
  const auto one = fit_all(1), two = fit_all(2);
  for (size_t k = 0; k < 2; ++k) EXPECT_EQ(one[k], two[k]) << k;
}
