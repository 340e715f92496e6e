#include "data/provenance.h"

#include "lookat_commit.h"  // generated at every build: LOOKAT_COMMIT

namespace lookat::data {

std::string lookat_commit() { return LOOKAT_COMMIT; }

}  // namespace lookat::data
