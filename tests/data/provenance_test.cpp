// The one hash of lookat's fingerprints is the standard FNV-1a-64, and the
// robot's fingerprint changes with every number of the model.
#include "data/provenance.h"

#include <gtest/gtest.h>

#include <array>

#include "data/fnv1a.h"

namespace lookat::data {
namespace {

std::string fnv1a(std::string_view text) {
  Fnv1a hash;
  hash.mix(text);
  return hash.text();
}

TEST(Fnv1a, MatchesTheStandardTestVectors) {
  // The reference values of FNV-1a-64 (Fowler, Noll, Vo; as `fnv1a64` tools print them).
  EXPECT_EQ(fnv1a(""), "cbf29ce484222325");
  EXPECT_EQ(fnv1a("a"), "af63dc4c8601ec8c");
  EXPECT_EQ(fnv1a("foobar"), "85944171f73967e8");
  // Fed in pieces, the same value.
  Fnv1a pieces;
  pieces.mix(std::string_view("foo"));
  pieces.mix(std::string_view("bar"));
  EXPECT_EQ(pieces.text(), "85944171f73967e8");
  EXPECT_EQ(Fnv1a::hex(0x1f), "000000000000001f");
  // The legacy basis gives other values (what format-1 files carry).
  Fnv1a legacy(kLegacyFnv1aOffsetBasis);
  legacy.mix(std::string_view("a"));
  EXPECT_NE(legacy.text(), "af63dc4c8601ec8c");
}

TEST(Provenance, TheRobotsHashChangesWithTheModel) {
  const robot::RobotModel& standard = robot::default_model();
  const std::string h = robot_model_hash(standard);
  EXPECT_EQ(h.size(), 16u);
  robot::RobotModel copy = standard;
  EXPECT_EQ(robot_model_hash(copy), h);
  const std::array<void (*)(robot::RobotModel&), 5> edits = {
      [](robot::RobotModel& m) { m.p_flange_cam.x() += 0.01; },
      [](robot::RobotModel& m) { m.dh[2].d += 1e-6; },
      [](robot::RobotModel& m) { m.upper[3] -= 0.1; },
      [](robot::RobotModel& m) { m.camera_fovy_deg = 60.0; },
      [](robot::RobotModel& m) { m.mounts[1].yaw += 0.01; },
  };
  for (size_t i = 0; i < edits.size(); ++i) {
    robot::RobotModel edited = standard;
    edits[i](edited);
    EXPECT_NE(robot_model_hash(edited), h) << "edit " << i;
  }
}

}  // namespace
}  // namespace lookat::data
