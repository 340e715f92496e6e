// rollouts.csv: written and read back in one format.
#include "data/rollout_table.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "support/temp_dir.h"

namespace lookat::data {
namespace {

TEST(RolloutTable, ReadsBackWhatItWritesAndLeavesOutTornOrMalformedRows) {
  testing::TempDir dir;
  const std::filesystem::path csv = dir.path() / kRolloutTableFile;
  EXPECT_TRUE(read_rollout_table(csv).empty());  // no file: no rows
  const RolloutOutcome measured{1000000, true, 412, 2, 0.1 + 0.2};  // an inexact double, read back exactly
  const RolloutOutcome unmeasured{1000001, false, 900, 0};
  std::ofstream(csv) << rollout_table_header() << rollout_table_row(measured) << rollout_table_row(unmeasured)
                     << "1000002,1,300,0\n"       // a row of a version before target_in_view
                     << "1000003,2,300,0,\n"      // success is 0 or 1
                     << "1000004,1,-5,0,\n"       // steps are not negative
                     << "1000005;1;300;0;\n"      // not this format
                     << "1000006,1,300,0,0.5x\n"  // trailing junk
                     << "1000007,1,300,0,0.5";    // torn: the process died before its newline
  const std::vector<RolloutOutcome> rows = read_rollout_table(csv);
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[0].seed, measured.seed);
  EXPECT_TRUE(rows[0].success);
  EXPECT_EQ(rows[0].steps, 412);
  EXPECT_EQ(rows[0].ik_failures, 2);
  EXPECT_EQ(rows[0].target_in_view, measured.target_in_view);
  EXPECT_EQ(rows[1].seed, unmeasured.seed);
  EXPECT_FALSE(rows[1].success);
  EXPECT_TRUE(std::isnan(rows[1].target_in_view));
  EXPECT_EQ(rows[2].seed, 1000002u);
  EXPECT_TRUE(std::isnan(rows[2].target_in_view));
  EXPECT_EQ(rollout_table_header(), "seed,success,steps,ik_failures,target_in_view\n");
  EXPECT_EQ(rollout_table_row(unmeasured), "1000001,0,900,0,\n");
}

}  // namespace
}  // namespace lookat::data
