// run_raw_webgpu where the build has no WebGPU backend (configured with -DHM_TURN_OFF=webgpu).
#include <stdexcept>

#include "grid.h"

namespace hm::bench {

GridResult run_raw_webgpu(const GridCase&) {
    throw std::runtime_error("raw WebGPU: this build has no WebGPU backend (Dawn missing or HM_TURN_OFF=webgpu)");
}

}  // namespace hm::bench
