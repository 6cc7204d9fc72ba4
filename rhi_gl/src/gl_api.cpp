#include "gl_api.h"

#include <array>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <tuple>
#include <vector>

#include "hm/rhi/types.h"

namespace hm::gl {

namespace {

// HM_GL_CALL_COUNTS=<file>: every GL call the backend makes is counted per debug group (the RHI
// opens one per labelled pass and label), and the counts are appended to <file> when the
// process ends, as "group <name> x<times entered>: glName <calls> ...". It shows what the
// backend asks of the driver per pass and per draw next to a direct GL loop (issue 34). The
// counting wrappers are process-wide: use one GL context provider per process.
enum : size_t {
#define HM_GL_INDEX(name, upper) k##name,
    HM_GL_FUNCTIONS(HM_GL_INDEX)
#undef HM_GL_INDEX
        kFunctionCount
};

constexpr const char* kFunctionNames[] = {
#define HM_GL_NAME(name, upper) "gl" #name,
    HM_GL_FUNCTIONS(HM_GL_NAME)
#undef HM_GL_NAME
};

using Counts = std::array<uint64_t, kFunctionCount>;

struct CallLog {
    std::string file;
    std::vector<std::string> stack{"(outside any group)"};
    std::map<std::string, Counts> counts;
    std::map<std::string, uint64_t> entered;
    Counts* current = &counts[stack.back()];

    void push(const char* label, GLsizei length) {
        stack.push_back(length < 0 ? std::string(label) : std::string(label, size_t(length)));
        ++entered[stack.back()];
        current = &counts[stack.back()];
    }
    void pop() {
        if (stack.size() > 1) stack.pop_back();
        current = &counts[stack.back()];
    }
    ~CallLog() {
        FILE* f = std::fopen(file.c_str(), "a");
        if (!f) return;
        for (const auto& [group, c] : counts) {
            std::fprintf(f, "group %s x%llu:", group.c_str(), static_cast<unsigned long long>(entered[group]));
            for (size_t i = 0; i < kFunctionCount; ++i)
                if (c[i]) std::fprintf(f, " %s %llu", kFunctionNames[i], static_cast<unsigned long long>(c[i]));
            std::fprintf(f, "\n");
        }
        std::fclose(f);
    }
};

CallLog* call_log() {
    static CallLog* log = [] {
        const char* file = std::getenv("HM_GL_CALL_COUNTS");
        if (!file || !*file) return static_cast<CallLog*>(nullptr);
        static CallLog instance;
        instance.file = file;
        return &instance;
    }();
    return log;
}

template <size_t I, typename F>
struct Counted;
template <size_t I, typename R, typename... A>
struct Counted<I, R (*)(A...)> {
    static inline R (*real)(A...) = nullptr;
    static R call(A... a) {
        CallLog& log = *call_log();
        ++(*log.current)[I];
        if constexpr (I == kPushDebugGroup) {
            const auto args = std::tie(a...);
            log.push(std::get<3>(args), std::get<2>(args));
        }
        if constexpr (I == kPopDebugGroup) log.pop();
        return real(a...);
    }
};

}  // namespace

GlApi load_gl_api(const GetProcAddress& get_proc, const std::string& provider) {
    GlApi api;
#define HM_GL_LOAD(name, upper)                                                                \
    api.name = reinterpret_cast<PFNGL##upper##PROC>(get_proc("gl" #name));                     \
    if (!api.name)                                                                             \
        throw rhi::Error(rhi::ErrorCode::Driver, "GL backend (" + provider +                   \
                                                     "): the driver does not provide gl" #name \
                                                     " (OpenGL 4.5 core needs it). Try another GL context provider or --backend vulkan.");
    HM_GL_FUNCTIONS(HM_GL_LOAD)
#undef HM_GL_LOAD
    // The ARB entry point has the same signature as the 4.6 core one. A provider may return a
    // pointer for a name the driver lacks: the device uses it only where the version or the
    // extension string says it exists.
    api.MultiDrawElementsIndirectCount =
        reinterpret_cast<PFNGLMULTIDRAWELEMENTSINDIRECTCOUNTPROC>(get_proc("glMultiDrawElementsIndirectCount"));
    if (!api.MultiDrawElementsIndirectCount)
        api.MultiDrawElementsIndirectCount =
            reinterpret_cast<PFNGLMULTIDRAWELEMENTSINDIRECTCOUNTPROC>(get_proc("glMultiDrawElementsIndirectCountARB"));
    api.GetTextureSamplerHandleARB = reinterpret_cast<PFNGLGETTEXTURESAMPLERHANDLEARBPROC>(get_proc("glGetTextureSamplerHandleARB"));
    api.MakeTextureHandleResidentARB = reinterpret_cast<PFNGLMAKETEXTUREHANDLERESIDENTARBPROC>(get_proc("glMakeTextureHandleResidentARB"));
    api.MakeTextureHandleNonResidentARB =
        reinterpret_cast<PFNGLMAKETEXTUREHANDLENONRESIDENTARBPROC>(get_proc("glMakeTextureHandleNonResidentARB"));
    if (call_log()) {
#define HM_GL_COUNT(name, upper)                           \
    Counted<k##name, PFNGL##upper##PROC>::real = api.name; \
    api.name = &Counted<k##name, PFNGL##upper##PROC>::call;
        HM_GL_FUNCTIONS(HM_GL_COUNT)
#undef HM_GL_COUNT
    }
    return api;
}

}  // namespace hm::gl
