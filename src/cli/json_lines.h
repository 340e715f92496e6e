// The JSON-lines protocols of `lookat fk` and `lookat ik`: one request per
// input line, one answer per output line, flushed, in order. The first
// malformed line stops the run with an error naming its line number.
#pragma once

#include <iosfwd>

#include "ik/ik_solver.h"

namespace lookat::cli {

/// \return 0 when every line was answered, 1 after the first malformed line.
int run_fk_lines(std::istream& in, std::ostream& out, std::ostream& err);
int run_ik_lines(std::istream& in, std::ostream& out, std::ostream& err, const ik::Settings& settings = {});

}  // namespace lookat::cli
