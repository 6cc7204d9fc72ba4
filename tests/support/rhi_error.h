// Matching an rhi::Error by what it is (issue 28): its code, and the words or feature it names.
// REQUIRE_THROWS_MATCHES(expr, rhi::Error, test::IsRhiError(rhi::ErrorCode::Misuse, "words")).
#pragma once

#include <catch2/catch.hpp>

#include <sstream>
#include <string>

#include "hm/rhi/types.h"

namespace hm::test {

// An rhi::Error of `code` whose message contains `text` and whose feature contains `feature`.
class IsRhiError : public Catch::MatcherBase<rhi::Error> {
public:
    IsRhiError(rhi::ErrorCode code, std::string text, std::string feature = {})
        : code_(code), text_(std::move(text)), feature_(std::move(feature)) {}
    bool match(const rhi::Error& e) const override {
        return e.code() == code_ && std::string(e.what()).find(text_) != std::string::npos &&
               e.feature().find(feature_) != std::string::npos;
    }
    std::string describe() const override {
        std::ostringstream s;
        s << "is an rhi::Error of code " << rhi::to_string(code_) << " whose message contains \"" << text_ << "\"";
        if (!feature_.empty()) s << " and whose feature contains \"" << feature_ << "\"";
        return s.str();
    }

private:
    rhi::ErrorCode code_;
    std::string text_, feature_;
};

}  // namespace hm::test
