#include "bench/revision.h"

// The only file that sees the revision: a commit re-runs CMake (see
// CMakeLists.txt) and recompiles this file alone.
#ifndef GTRS_GIT_REVISION
#define GTRS_GIT_REVISION "unknown"
#endif

namespace gtrs::bench {

const char* HarnessRevision() { return GTRS_GIT_REVISION; }

}  // namespace gtrs::bench
