// What the CLI tests share: running the real lookat binary (its path is
// compiled in as LOOKAT_BIN) with a time limit, and reading what it wrote.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>

#include <stb/stb_image.h>

#include <map>
#include <set>

#include "base/statistics.h"
#include "cli/json_lines.h"
#include "data/dataset.h"
#include "study/study.h"
#include "robot/kinematics.h"
#include "geometry/rotation.h"


namespace lookat::cli {

namespace fs = std::filesystem;
using nlohmann::json;

struct Invocation {
  int exit_code;
  std::string out;
  std::string err;
};

// No command of a test runs longer than this (seconds; below ctest's limit of
// the CLI tests), whatever it waits for: it is killed and its test fails.
constexpr int kCommandLimitS = 600;
constexpr int kTimedOut = 124;  // timeout(1)'s exit status

// Runs a shell command line with input on stdin, capturing stdout and stderr,
// for at most kCommandLimitS seconds.
inline Invocation run_shell(const std::string& command_line, const std::string& input = "") {
  const fs::path dir = fs::temp_directory_path() / ("lookat_cli_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path script = dir / "command.sh", in = dir / "in", out = dir / "out", err = dir / "err";
  std::ofstream(script) << command_line << "\n";
  std::ofstream(in) << input;
  const std::string command = "timeout -k 10 " + std::to_string(kCommandLimitS) + " /bin/sh " + script.string() +
                              " <" + in.string() + " >" + out.string() + " 2>" + err.string();
  const int status = std::system(command.c_str());
  const auto slurp = [](const fs::path& p) {
    std::ifstream f(p);
    std::stringstream s;
    s << f.rdbuf();
    return s.str();
  };
  Invocation r{WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(out), slurp(err)};
  fs::remove_all(dir);
  EXPECT_NE(r.exit_code, kTimedOut) << "ran past " << kCommandLimitS << " s and was killed: " << command_line;
  return r;
}

// Runs `lookat args`.
inline Invocation lookat(const std::string& args, const std::string& input = "") {
  return run_shell(std::string(LOOKAT_BIN) + " " + args, input);
}

inline std::string q_json(const robot::Config& q) {
  return json(std::vector<double>(q.data(), q.data() + q.size())).dump();
}

class TempDir {
 public:
  TempDir() : path_(fs::temp_directory_path() / ("lookat_cli_data_" + std::to_string(::getpid()))) {
    fs::create_directories(path_);
  }
  ~TempDir() { fs::remove_all(path_); }
  std::string operator/(const std::string& name) const { return (path_ / name).string(); }

 private:
  fs::path path_;
};

inline std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// Runs `lookat args` until it kills itself (SIGKILL, as a crash would) the
// count-th time it passes `phase` (data/kill_point.h); returns its exit status.
inline int kill_at(const std::string& phase, int count, const std::string& args) {
  return run_shell("LOOKAT_TEST_KILL_AT=" + phase + ":" + std::to_string(count) + " " + std::string(LOOKAT_BIN) + " " +
                   args)
      .exit_code;
}
constexpr int kKilled = 128 + SIGKILL;

// What a run's metrics say, without the timings.
inline std::string losses(const std::string& metrics) {
  std::istringstream in(slurp(metrics));
  std::string out;
  for (std::string line; std::getline(in, line);) {
    const json m = json::parse(line);
    out += std::to_string(m.at("epoch").get<int>()) + ":" + m.at("loss").dump() + " ";
  }
  return out;
}

inline std::string sorted_rows(const std::string& csv) {
  std::istringstream in(slurp(csv));
  std::vector<std::string> rows;
  for (std::string line; std::getline(in, line);) rows.push_back(line);
  std::sort(rows.begin(), rows.end());
  std::string out;
  for (const auto& r : rows) out += r + "\n";
  return out;
}

inline json without_wall_time(const std::string& summary) {
  json s = json::parse(slurp(summary));
  s.erase("wall_s");
  return s;
}

}  // namespace lookat::cli
