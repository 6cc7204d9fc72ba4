// rhi::create_device: dispatches to the backend a DeviceDesc names. The cases come from
// backends.def through built_backends.inc, which rhi_backends/CMakeLists.txt writes: one
// HM_BUILT line per backend this build has, one HM_NOT_BUILT per backend turned off.
#include "hm/rhi/device.h"

#define HM_BUILT(Enum, ns)                                                   \
    namespace hm::ns {                                                       \
    std::unique_ptr<rhi::Device> create_device(const rhi::DeviceDesc& desc); \
    }
#define HM_NOT_BUILT(Enum, name)
#include "built_backends.inc"
#undef HM_BUILT
#undef HM_NOT_BUILT

namespace hm::rhi {

std::unique_ptr<Device> create_device(const DeviceDesc& desc) {
    // clang-format off
    switch (desc.backend) {
#define HM_BUILT(Enum, ns) case Backend::Enum: return ::hm::ns::create_device(desc);
#define HM_NOT_BUILT(Enum, name)                                                                           \
    case Backend::Enum:                                                                                    \
        throw Error(#Enum " backend unavailable: this build has none (configured with -DHM_TURN_OFF=" #name \
                    ", or what rhi_" #name "/ needs was missing)");
#include "built_backends.inc"
#undef HM_BUILT
#undef HM_NOT_BUILT
    }
    // clang-format on
    throw Error("rhi::create_device: unknown backend");
}

}  // namespace hm::rhi
