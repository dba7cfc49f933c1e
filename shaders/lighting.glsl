// The illumination equation, shared by vertex (Gouraud) and shade (flat, Phong, pbr):
// I = I_a k_a + sum_i f_att,i I_p,i [k_d (N.L_i) + k_s (R_i.V)^n], per channel, clamped to [0, 1];
// Blinn-Phong replaces R.V by N.H.  Spot lights multiply f_att by the falloff (s.v_s)^e inside
// their cone; directional lights have no attenuation.  No specular where N.L <= 0.
// Consumes: frame (eye, ambient, light count), lights through LIGHT(k, member), which the
// including shader defines, and the shadow maps (shadow.glsl) of lights that cast shadows.

// What the scene uses (SPEC_* in src/abi_defs.rs).  The host specialises the stages that
// include this file (vertex, setup, shade) to the scene, so that what it does not use compiles out; the defaults are the general
// variant, which handles every scene.
layout(constant_id = SPEC_POINT) const bool HAS_POINT = true;
layout(constant_id = SPEC_SPOT) const bool HAS_SPOT = true;
layout(constant_id = SPEC_DIRECTIONAL) const bool HAS_DIRECTIONAL = true;
layout(constant_id = SPEC_SPECULAR) const bool HAS_SPECULAR = true;
layout(constant_id = SPEC_ATTENUATION) const bool HAS_ATTENUATION = true;
layout(constant_id = SPEC_FLAT) const bool HAS_FLAT = true;
layout(constant_id = SPEC_GOURAUD) const bool HAS_GOURAUD = true;
layout(constant_id = SPEC_PHONG) const bool HAS_PHONG = true;
layout(constant_id = SPEC_TOON) const bool HAS_TOON = true;
layout(constant_id = SPEC_WIRE) const bool HAS_WIRE = true;
layout(constant_id = SPEC_BLINN) const bool HAS_BLINN = true;
layout(constant_id = SPEC_LIGHTS_SSBO) const bool LIGHTS_SSBO = true;
layout(constant_id = SPEC_MATERIALS_VARY) const bool MATERIALS_VARY = true;
layout(constant_id = SPEC_OBJECTS_VARY) const bool OBJECTS_VARY = true;
layout(constant_id = SPEC_MULTISAMPLE) const bool MULTISAMPLE = true;
layout(constant_id = SPEC_MICRO) const bool MICRO = true;
layout(constant_id = SPEC_PBR) const bool HAS_PBR = true;
// The native pipeline (LIGHTING_NO_SHADOWS) has no shadow maps.
#ifndef LIGHTING_NO_SHADOWS
layout(constant_id = SPEC_SHADOWS) const bool HAS_SHADOWS = true;
#include "shadow.glsl"
#endif

// x^n with 0^0 = 1 (n = 0 is a constant term; GLSL's pow(0, 0) is undefined).
float power(float x, float n) {
    return n == 0.0 ? 1.0 : pow(x, n);
}

// pi f_r (N.L) of the metallic-roughness BRDF of glTF 2.0 (Appendix B) for material m
// (SHADING_PBR: kd.rgb the base colour, ka.w the metalness, kd.w the roughness), unit N, L, V and
// ndl = N.L > 0, in the specification's form:
//   f_r = (1 - metallic) [(1 - F_d) base / pi + F_d S] + metallic F_m S,   S = D V_GGX,
//   F_d = 0.04 + 0.96 (1 - |V.H|)^5,  F_m = base + (1 - base) (1 - |V.H|)^5,
//   D = alpha^2 X(N.H) / (pi ((N.H)^2 (alpha^2 - 1) + 1)^2),  alpha = roughness^2,
//   V_GGX = X(H.L) X(H.V) / (2 (|N.L| sqrt((N.V)^2 (1 - alpha^2) + alpha^2)
//                               + |N.V| sqrt((N.L)^2 (1 - alpha^2) + alpha^2)))
// with X(x) = 1 for x > 0, else 0 (V_GGX is Smith's height-correlated form).  The reference's
// metallic_roughness (src/reference/shade.rs) is the same in f64.
vec3 pbr_term(MaterialGpu m, vec3 N, vec3 L, vec3 V, float ndl) {
    vec3 base = m.kd.rgb;
    float metallic = m.ka.w;
    vec3 H = L + V;
    float hl = length(H);
    H = hl > 0.0 ? H / hl : vec3(0.0);
    float vdh = dot(V, H);
    float s = 1.0 - abs(vdh);
    float s5 = s * s * s * s * s;
    float fd = 0.04 + 0.96 * s5;
    vec3 fm = base + (vec3(1.0) - base) * s5;
    float ndh = dot(N, H);
    float sv = 0.0;  // pi D V_GGX: the pi of the distribution cancels the light's
    if (ndh > 0.0 && vdh > 0.0 && dot(L, H) > 0.0) {
        float a = m.kd.w * m.kd.w;
        float a2 = a * a;
        float ndv = abs(dot(N, V));
        float d = ndh * ndh * (a2 - 1.0) + 1.0;
        sv = a2 / (d * d) * 0.5
            / (ndl * sqrt(ndv * ndv * (1.0 - a2) + a2) + ndv * sqrt(ndl * ndl * (1.0 - a2) + a2));
    }
    vec3 dielectric = (1.0 - fd) * base + fd * sv;
    return mix(dielectric, fm * sv, metallic) * ndl;
}

// The term of light k at world point P with unit normal N for material m, V towards the eye:
// f_att I_p [k_d (N.L) + k_s (R.V)^n], times the light's shadow factor when `casting` (a
// constant at each call, so that only the loop over casting lights holds the lookup).
vec3 light_term(uint k, MaterialGpu m, vec3 P, vec3 N, vec3 V, bool blinn, bool casting) {
    // With one light kind in the scene the kind is a constant and its branches fold away.
    const bool one_kind = int(HAS_POINT) + int(HAS_SPOT) + int(HAS_DIRECTIONAL) <= 1;
    const uint only_kind = HAS_SPOT ? LIGHT_SPOT : (HAS_DIRECTIONAL ? LIGHT_DIRECTIONAL : LIGHT_POINT);
    // Fields are read one by one, only where the light's kind uses them: every load is paid
    // per lane on lavapipe.
    uint kind = one_kind ? only_kind : LIGHT(k, kind);
    vec3 L;
    float f = 1.0;
    if (kind == LIGHT_DIRECTIONAL) {
        L = -LIGHT(k, direction.xyz);
    } else {
        vec3 Lv = LIGHT(k, position.xyz) - P;
        float d = length(Lv);
        if (!(d > 0.0)) return vec3(0.0);  // light on the surface: no direction
        L = Lv / d;
        if (HAS_ATTENUATION) {  // else every light's is (1, 0, 0) with no range: f = 1 exactly
            vec4 att = LIGHT(k, attenuation);
            f = 1.0 / (att.x + att.y * d + att.z * d * d);
            if (att.w > 0.0) {
                // A light of range r: the window clamp(1 - (d/r)^4, 0, 1)^2.
                float q = d / att.w;
                q *= q;
                float win = clamp(1.0 - q * q, 0.0, 1.0);
                f *= win * win;
            }
        }
        if (kind == LIGHT_SPOT) {
            vec4 axis = LIGHT(k, direction);
            float c = dot(-L, axis.xyz);
            if (c < axis.w) return vec3(0.0);  // outside the cone
            f *= power(c, LIGHT(k, intensity.w));
        }
    }
    float ndl = dot(N, L);
    if (ndl <= 0.0) return vec3(0.0);
#ifndef LIGHTING_NO_SHADOWS
    if (casting) {
        // The shadow factor multiplies the diffuse and specular terms.
        float s = shadow_factor(LIGHT(k, shadow), kind == LIGHT_POINT, LIGHT(k, position.xyz), LIGHT(k, direction.xyz), P, N, L);
        if (s <= 0.0) return vec3(0.0);
        f *= s;
    }
#endif
    if (HAS_PBR && m.mode.x == SHADING_PBR) return f * LIGHT(k, intensity.rgb) * pbr_term(m, N, L, V, ndl);
    float spec = 0.0;  // every k_s is 0 without HAS_SPECULAR, so the term is 0 exactly
    if (HAS_SPECULAR) {
        float base = blinn ? max(dot(N, normalize(L + V)), 0.0) : max(dot(2.0 * ndl * N - L, V), 0.0);
        spec = power(base, m.ks.w);
    }
    if (HAS_TOON && m.mode.x == SHADING_TOON) {
        // Cel bands: diffuse rounded up to the next level, specular down.
        float bands = float(m.mode.z);
        ndl = ceil(ndl * bands) / bands;
        spec = floor(spec * bands) / bands;
    }
    vec3 term = HAS_SPECULAR ? m.kd.rgb * ndl + m.ks.rgb * spec : m.kd.rgb * ndl;
    return f * LIGHT(k, intensity.rgb) * term;
}

// At world point P with unit normal N, for material m.
vec3 illuminate(MaterialGpu m, vec3 P, vec3 N) {
    // eye.w = 0: an orthographic camera, V the same direction everywhere.
    vec3 V = normalize(frame.eye.xyz - P * frame.eye.w);
    vec3 I = frame.ambient.rgb * m.ka.rgb;
    bool pbr = HAS_PBR && m.mode.x == SHADING_PBR;
    if (pbr) I += m.ks.rgb;  // the emission
    bool blinn = HAS_BLINN && !pbr && (m.mode.y & MATERIAL_BLINN) != 0u;
    for (uint k = 0u; k < frame.light_count; ++k) {
#ifndef LIGHTING_NO_SHADOWS
        // Casting lights are added by the loop below (only their number of times: lavapipe
        // runs code under a condition for every lane, masked, so a lookup in this loop would
        // cost every light a lookup).
        if (HAS_SHADOWS && LIGHT(k, shadow) != NO_SHADOW) continue;
#endif
        I += light_term(k, m, P, N, V, blinn, false);
    }
#ifndef LIGHTING_NO_SHADOWS
    if (HAS_SHADOWS) {  // else no light casts, and the lookup compiles out
        // frame.shadow.w casting lights; slot j of shadow_views names the j-th one.
        for (uint j = 0u; j < uint(frame.shadow.w); ++j) {
            I += light_term(shadow_views[j].caster, m, P, N, V, blinn, true);
        }
    }
#endif
    return clamp(I, 0.0, 1.0);
}
