// The rasterization rules of points, lines and triangles as the tests' truth, independent of
// any renderer: which pixels a primitive covers, for geometry that keeps clear of the rules'
// ties. Vulkan (Bresenham or rectangular lines) and GL (diamond exit) agree on such geometry:
//  - a 1-pixel point covers the pixel it lies in;
//  - a 1-pixel line covers, along its major axis, each pixel whose centre lies strictly between
//    its end points, the one whose centre is nearest the line on the minor axis. The geometry
//    must keep every such minor offset within 0.4 of a centre, and each end point inside its
//    pixel's diamond on the side the line leaves from (start) or arrives at (end), so that the
//    first pixel is drawn and the last one not under every rule;
//  - a triangle covers the pixel centres strictly inside it (no centre on an edge).
// Coordinates are framebuffer pixels, y down. A geometry that breaks a rule is a REQUIRE failure
// (the test's own mistake, not the renderer's).
#pragma once

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <functional>

namespace hm::test::raster {

struct Px {
    double x, y;
};
using Cover = std::function<void(int x, int y)>;

inline void point(Px p, const Cover& cover) { cover(int(std::floor(p.x)), int(std::floor(p.y))); }

inline void line(Px a, Px b, const Cover& cover) {
    const bool x_major = std::abs(b.x - a.x) >= std::abs(b.y - a.y);
    auto major = [&](Px p) { return x_major ? p.x : p.y; };
    auto minor = [&](Px p) { return x_major ? p.y : p.x; };
    const double sign = major(b) > major(a) ? 1.0 : -1.0;
    auto frac = [](double v) { return v - std::floor(v); };
    for (Px p : {a, b}) {
        const double f = frac(major(p));
        // Before its pixel's centre in the direction of travel: the start pixel is drawn, the end one not.
        REQUIRE((sign > 0 ? f < 0.5 : f > 0.5));
        REQUIRE(std::abs(f - 0.5) + std::abs(frac(minor(p)) - 0.5) < 0.45);  // inside the diamond
    }
    const double lo = std::min(major(a), major(b)), hi = std::max(major(a), major(b));
    for (int i = int(std::floor(lo)); i + 0.5 < hi; ++i) {
        if (i + 0.5 <= lo) continue;
        const double t = (i + 0.5 - major(a)) / (major(b) - major(a));
        const double m = minor(a) + t * (minor(b) - minor(a));
        REQUIRE(std::abs(m - (std::floor(m) + 0.5)) <= 0.4);  // clear of the rules' ties
        if (x_major)
            cover(i, int(std::floor(m)));
        else
            cover(int(std::floor(m)), i);
    }
}

inline void triangle(Px a, Px b, Px c, uint32_t width, uint32_t height, const Cover& cover) {
    auto edge = [](Px p, Px q, double x, double y) { return (q.x - p.x) * (y - p.y) - (q.y - p.y) * (x - p.x); };
    for (uint32_t y = 0; y < height; ++y)
        for (uint32_t x = 0; x < width; ++x) {
            const double e[3] = {edge(a, b, x + 0.5, y + 0.5), edge(b, c, x + 0.5, y + 0.5), edge(c, a, x + 0.5, y + 0.5)};
            REQUIRE((e[0] != 0 && e[1] != 0 && e[2] != 0));  // no centre on an edge
            if ((e[0] > 0 && e[1] > 0 && e[2] > 0) || (e[0] < 0 && e[1] < 0 && e[2] < 0)) cover(int(x), int(y));
        }
}

}  // namespace hm::test::raster
