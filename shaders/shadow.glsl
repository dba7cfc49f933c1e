// Shadow-map lookup, included by lighting.glsl: the shadow factor in [0, 1] of one light at a
// shaded point, which multiplies that light's diffuse and specular terms.
// Consumes: shadow_views[] (ShadowViewGpu: each map's world -> clip and texel size) and
// shadow_maps[] (nearest depth z/w per texel, infinity where nothing was drawn), both rendered
// by the host from depth-only passes of vertex, setup, binning and fill (src/gpu/shadows.rs),
// and frame.shadow (bias, normal offset, filter radius).  The algorithm is
// src/scene/shadow.rs's module docs; the reference's f64 copy is src/reference/shadows.rs.

// The views in a uniform buffer: lavapipe reads it faster than a storage buffer.
layout(std140, set = 0, binding = BIND_SHADOW_VIEWS) uniform ShadowViewsUbo { ShadowViewGpu shadow_views[MAX_SHADOW_VIEWS]; };
layout(std430, set = 0, binding = BIND_SHADOW_MAPS) readonly buffer ShadowMapsBlock { float shadow_maps[]; };

// The filter's radius: a constant in the specialised variants, so that its loops unroll.
layout(constant_id = SPEC_SHADOW_PCF_VARY) const bool SHADOW_PCF_VARY = true;
layout(constant_id = SPEC_SHADOW_PCF_R1) const bool SHADOW_PCF_R1 = true;
layout(constant_id = SPEC_SHADOW_PCF_R2) const bool SHADOW_PCF_R2 = true;
const int SHADOW_PCF_FIXED = (SHADOW_PCF_R1 ? 1 : 0) + (SHADOW_PCF_R2 ? 2 : 0);

// The slope tan(theta) the bias scales with stops growing here (crate::scene::shadow::MAX_SLOPE).
const float SHADOW_MAX_SLOPE = 20.0;

// The cube face of direction d from a point light: +x, -x, +y, -y, +z, -z; ties go to x, then y.
uint cube_face(vec3 d) {
    vec3 a = abs(d);
    if (a.x >= a.y && a.x >= a.z) return d.x < 0.0 ? 1u : 0u;
    if (a.y >= a.z) return d.y < 0.0 ? 3u : 2u;
    return d.z < 0.0 ? 5u : 4u;
}

// Face k of the cube looks along f with right s and up u (the cameras of
// crate::scene::shadow::light_views): its clip coordinates are (s.E, -u.E, B - A (f.E), f.E).
void cube_axes(uint face, out vec3 f, out vec3 sr, out vec3 up) {
    if (face < 2u) {
        float g = face == 0u ? 1.0 : -1.0;
        f = vec3(g, 0.0, 0.0); sr = vec3(0.0, 0.0, g); up = vec3(0.0, 1.0, 0.0);
    } else if (face < 4u) {
        float g = face == 2u ? 1.0 : -1.0;
        f = vec3(0.0, g, 0.0); sr = vec3(g, 0.0, 0.0); up = vec3(0.0, 0.0, 1.0);
    } else {
        float g = face == 4u ? 1.0 : -1.0;
        f = vec3(0.0, 0.0, g); sr = vec3(-g, 0.0, 0.0); up = vec3(0.0, 1.0, 0.0);
    }
}

// 1 if tap (x, y), beyond the edge of the face with axes (f, sr, up), does not hide the point
// at E from the light, else 0.  Counting such taps as lit (as beyond a spot's map) drew a light
// line through every shadow crossing a face boundary, the filter's footprint half off its face:
// the tap's texel centre continues the face's plane, so its direction lies in a neighbouring
// face, whose texel there is compared with the point's depth in that face.  `nf`: the views'
// A and B (texel.zw, the same for all six faces).  The map of face g starts at cube + g size^2.
uint cube_tap(uint cube, int size, vec3 E, vec3 f, vec3 sr, vec3 up, vec2 nf, int x, int y) {
    float fs = float(size);
    vec2 ndc = (vec2(x, y) + 0.5) * (2.0 / fs) - 1.0;
    vec3 T = f + sr * ndc.x - up * ndc.y;
    uint g = cube_face(T);
    vec3 f2, s2, u2;
    cube_axes(g, f2, s2, u2);
    float fd = dot(f2, E);
    // Only a map far smaller than the filter reaches round to where the point is behind face g.
    if (!(fd > 0.0)) return 1u;
    float tw = dot(f2, T);
    int x2 = clamp(int(floor((dot(s2, T) / tw + 1.0) * 0.5 * fs)), 0, size - 1);
    int y2 = clamp(int(floor((-dot(u2, T) / tw + 1.0) * 0.5 * fs)), 0, size - 1);
    float depth = (nf.y - nf.x * fd) / fd;
    return depth <= shadow_maps[cube + g * uint(size * size) + uint(y2 * size + x2)] ? 1u : 0u;
}

// The shadow factor of the light whose first view is `view0` at world point P with unit normal
// N, L the unit direction towards the light (N.L > 0); `point`: a point light at `origin`;
// `axis`: a spot light's unit axis.  Every load but the map's texels is the same for every
// lane (view0's fields): a point light's cube face is projected here from the face's axes
// rather than by loading the face's matrix lane by lane, which lavapipe pays per lane.
float shadow_factor(uint view0, bool point, vec3 origin, vec3 axis, vec3 P, vec3 N, vec3 L) {
    vec3 D = P - origin;
    vec4 t0 = shadow_views[view0].texel;
    // A perspective texel grows with the view distance: for a cube face the largest coordinate
    // from the light, for a spot the distance along its axis (the clip w of the view).
    vec3 a = abs(D);
    float w0 = t0.y > 0.0 ? max(point ? max(a.x, max(a.y, a.z)) : dot(D, axis), 0.0) : 1.0;
    float texel = t0.x * w0;
    float c = clamp(dot(N, L), 0.0, 1.0);
    float slope = c > 0.0 ? min(sqrt(1.0 - c * c) / c, SHADOW_MAX_SLOPE) : SHADOW_MAX_SLOPE;
    int r = SHADOW_PCF_VARY ? int(frame.shadow.z) : SHADOW_PCF_FIXED;
    float along = frame.shadow.x * texel * (1.0 + (float(r) + 1.0) * slope);
    vec3 Q = P + N * (frame.shadow.y * texel) + L * along;
    int size = int(shadow_views[view0].size);
    uint cube = shadow_views[view0].first;
    uint first = cube;
    vec4 q;
    vec3 E = vec3(0.0), f = E, sr = E, up = E;
    if (point) {
        // Clip (s.E, -u.E, B - A (f.E), f.E) (cube_axes), with A = far / (near - far) and
        // B = near far / (near - far) from texel.zw.
        E = Q - origin;
        uint face = cube_face(E);
        cube_axes(face, f, sr, up);
        float fd = dot(f, E);
        q = vec4(dot(sr, E), -dot(up, E), t0.w - t0.z * fd, fd);
        first += face * uint(size * size);
    } else {
        q = shadow_views[view0].view_proj * vec4(Q, 1.0);
    }
    if (!(q.w > 0.0)) return 1.0;
    float fs = float(size);
    float u = (q.x / q.w + 1.0) * 0.5 * fs;
    float y = (q.y / q.w + 1.0) * 0.5 * fs;
    float depth = q.z / q.w;
    // Far outside the map (or not finite): lit, as every texel beyond the map is.
    if (!(abs(u) < 4.0 * fs && abs(y) < 4.0 * fs)) return 1.0;
    int x0 = int(floor(u)), y0 = int(floor(y));
    uint lit = 0u;
    for (int dy = -r; dy <= r; ++dy) {
        for (int dx = -r; dx <= r; ++dx) {
            int x = x0 + dx, yy = y0 + dy;
            if (x < 0 || yy < 0 || x >= size || yy >= size) {
                lit += point ? cube_tap(cube, size, E, f, sr, up, t0.zw, x, yy) : 1u;
            } else {
                lit += depth <= shadow_maps[first + uint(yy * size + x)] ? 1u : 0u;
            }
        }
    }
    float side = float(2 * r + 1);
    return float(lit) / (side * side);
}
