// Temporary output files (common/temp_files.h): the sweep of those a SIGKILLed writer left.
// (Their removal on SIGINT/SIGTERM is tested end to end: TonemapCli.SignalsMidWriteLeaveNoTemporaryFile.)
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "common/temp_files.h"
#include "tests/support/test_support.h"

namespace darkroom {
namespace {

using TempFilesTest = testing::TempDirTest;

TEST_F(TempFilesTest, SweepRemovesOnlyTheTemporariesOfDeadWriters) {
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  ASSERT_GT(child, 0);
  ASSERT_EQ(::waitpid(child, nullptr, 0), child);  // reaped: its pid is no process now
  const std::string dead = std::to_string(child), alive = std::to_string(::getpid());
  const std::vector<std::string> names = {".x.png.tmp-" + dead + "-0badf00d.png",  // stale: removed
                                          ".x.png.tmp-" + alive + "-12345678.png",  // ours: kept
                                          ".y.png.tmp-" + dead + "-0badf00d.png",   // another target
                                          ".x.png.tmp-notapid.png", "x.png"};
  for (const std::string& name : names) std::ofstream(path(name)) << "x";
  remove_stale_temp_files(dir().string(), ".x.png.tmp-");
  EXPECT_FALSE(std::filesystem::exists(path(names[0])));
  for (std::size_t i = 1; i < names.size(); ++i) EXPECT_TRUE(std::filesystem::exists(path(names[i]))) << names[i];
  remove_stale_temp_files(path("missing-folder"), ".x.png.tmp-");  // nothing to sweep, no error
}

}  // namespace
}  // namespace darkroom
