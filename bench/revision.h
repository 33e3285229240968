#pragma once

namespace gtrs::bench {

// The git revision the harness was built from ("unknown" outside a checkout).
const char* HarnessRevision();

}  // namespace gtrs::bench
