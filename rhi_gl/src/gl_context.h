// Where the GL context comes from: the providers behind the public seam hm/rhi_gl/context.h
// (Context, create_context), and what the backend alone needs of them.
#pragma once

#include <string>

#include "gl_api.h"
#include "hm/rhi/types.h"
#include "hm/rhi_gl/context.h"

namespace hm::gl {

// The text appended to every provider failure.
std::string provider_alternatives(rhi::GlContext failed);

}  // namespace hm::gl
