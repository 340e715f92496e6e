// What produced a result: the program's version and the commit it was built
// from, recorded in datasets, run directories, evaluations and exports.
#pragma once

#include <string>

namespace lookat::data {

/// \brief The git commit of the source tree the binary was built from
/// (12 hex digits, "-dirty" with uncommitted changes), or "unknown".
std::string lookat_commit();

}  // namespace lookat::data
