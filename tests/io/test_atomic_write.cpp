// An existing output is never left half-written, even when the writer is killed by a signal mid-write.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <random>
#include <thread>

#include "lspbd/io/io.hpp"
#include "support/temp_dir.hpp"

using namespace lspbd;

TEST(AtomicWrite, KilledWriterNeverLeavesAPartialFile) {
  lspbd::test::TempDir dir;
  const auto target = dir.path() / "out.csv";
  const std::string a(8 << 20, 'a'), b(8 << 20, 'b');  // 8 MiB each: a write takes a while
  write_file_atomic(target, a);
  std::mt19937 rng(1);
  std::uniform_int_distribution<int> delay_us(0, 30000);
  int kills = 0;
  for (int round = 0; round < 20; ++round) {
    const pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      for (int i = 0;; ++i) write_file_atomic(target, i % 2 ? a : b);  // until killed
    }
    std::this_thread::sleep_for(std::chrono::microseconds(delay_us(rng)));
    ::kill(child, SIGKILL);
    int status = 0;
    ::waitpid(child, &status, 0);
    kills += WIFSIGNALED(status);
    const std::string now = read_file(target);
    ASSERT_EQ(now.size(), a.size()) << "round " << round;
    ASSERT_TRUE(now == a || now == b) << "round " << round << ": a mix of two writes";
  }
  EXPECT_EQ(kills, 20);
}
