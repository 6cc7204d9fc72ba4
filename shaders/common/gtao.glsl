// GTAO helpers (Jimenez et al. 2016, "Practical Realtime Strategies for Accurate Indirect
// Occlusion"). Pure functions shared by the GTAO compute pass, the contact-shadow pass and the
// forward pass. Everything is written with `precise` and explicit fma so that lavapipe
// (SPIR-V) and llvmpipe (GLSL) evaluate the same operations in the same order (PLATFORM.md):
// no acos/asin/mix/dot/normalize built-ins.
#ifndef HM_GTAO_GLSL
#define HM_GTAO_GLSL

#define GTAO_PI 3.14159265358979
#define GTAO_HALF_PI 1.57079632679490

// Multi-bounce approximation: AO of a surface of the given albedo with interreflections, so
// bright surfaces are not over-darkened (fit from the paper, per channel).
vec3 gtao_multibounce(float ao, vec3 albedo) {
    precise vec3 a = fma(albedo, vec3(2.0404), vec3(-0.3324));
    precise vec3 b = fma(albedo, vec3(-4.7951), vec3(0.6417));
    precise vec3 c = fma(albedo, vec3(2.7552), vec3(0.6903));
    precise vec3 r = fma(fma(a, vec3(ao), b), vec3(ao), c) * ao;
    return max(vec3(ao), r);
}

// acos without the built-in (not bit-identical across Mesa's front ends): Abramowitz & Stegun
// 4.4.45, |error| < 7e-5 rad, from sqrt and fma only.
float gtao_acos(float x) {
    precise float ax = min(abs(x), 1.0);
    precise float p = fma(fma(fma(-0.0187293, ax, 0.0742610), ax, -0.2121144), ax, 1.5707288);
    precise float r = sqrt(1.0 - ax) * p;
    return x >= 0.0 ? r : GTAO_PI - r;
}

// Interleaved gradient noise (Jimenez 2014) of a pixel: deterministic, in [0, 1).
float gtao_noise(ivec2 pixel) {
    precise float f = fract(fma(0.06711056, float(pixel.x), 0.00583715 * float(pixel.y)));
    precise float n = fract(52.9829189 * f);
    return n;
}

// A second, decorrelated per-pixel value (R2 low-discrepancy sequence), for the step jitter.
float gtao_noise2(ivec2 pixel) {
    precise float n = fract(fma(0.7548776662, float(pixel.x), 0.5698402910 * float(pixel.y)));
    return n;
}

// Cosine-weighted visibility of one slice side: the inner integral of GTAO for horizon angle h
// (from the view vector) and projected normal angle n. Both sides summed over an unoccluded
// slice (h = n -/+ pi/2) give cos(n) + n sin(n).
float gtao_integrate_arc(float h, float n, float cos_n, float sin_n) {
    precise float r = (fma(2.0 * h, sin_n, cos_n) - cos(fma(2.0, h, -n))) * 0.25;
    return r;
}

// Bent normal of a slice in the slice's basis: x along the slice direction orthogonal to the
// view vector, y along the view vector (unnormalised; XeGTAO's closed form).
vec2 gtao_slice_bent(float h0, float h1, float n) {
    precise float t0 = (6.0 * sin(h0 - n) - sin(fma(3.0, h0, -n)) + 6.0 * sin(h1 - n) - sin(fma(3.0, h1, -n)) + 16.0 * sin(n) -
                        3.0 * (sin(h0 + n) + sin(h1 + n))) * (1.0 / 12.0);
    precise float t1 = (-cos(fma(3.0, h0, -n)) - cos(fma(3.0, h1, -n)) + 8.0 * cos(n) - 3.0 * (cos(h0 + n) + cos(h1 + n))) * (1.0 / 12.0);
    return vec2(t0, t1);
}

// Specular occlusion from the bent normal (GTSO, Jimenez 2016): the part of the specular cone
// (around R, aperture from the GGX alpha) that lies inside the visibility cone (around the bent
// normal, aperture from AO), with the spherical-cap intersection approximated by a smoothstep
// of the angle between the cones (Oat & Sander 2007). Unit vectors; roughness is perceptual.
float gtso(vec3 bent, vec3 R, float ao, float roughness) {
    precise float alpha = roughness * roughness;
    precise float cos_v = sqrt(clamp(1.0 - ao, 0.0, 1.0));       // visibility cone
    precise float cos_s = exp2(-3.321928 * alpha * alpha);        // specular cone
    precise float cos_b = fma(bent.x, R.x, fma(bent.y, R.y, bent.z * R.z));
    float r1 = gtao_acos(cos_v), r2 = gtao_acos(cos_s), d = gtao_acos(cos_b);
    float cap;
    precise float full = 1.0 - max(cos_v, cos_s);
    if (min(r1, r2) <= max(r1, r2) - d) cap = full;               // one cone inside the other
    else if (r1 + r2 <= d) cap = 0.0;                             // disjoint
    else {
        precise float delta = abs(r1 - r2);
        precise float x = 1.0 - clamp((d - delta) / max(r1 + r2 - delta, 1e-4), 0.0, 1.0);
        precise float area = x * x * fma(-2.0, x, 3.0);
        cap = area * full;
    }
    precise float so = clamp(cap / max(1.0 - cos_s, 1e-6), 0.0, 1.0);
    // Fade specular occlusion out for near-mirror surfaces, where the cone test is unstable.
    precise float fade = smoothstep(0.01, 0.09, alpha);
    precise float r = fma(so - 1.0, fade, 1.0);
    return r;
}

#endif
