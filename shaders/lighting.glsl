// The illumination equation, shared by vertex (Gouraud) and shade (flat, Phong):
// I = I_a k_a + sum_i f_att,i I_p,i [k_d (N.L_i) + k_s (R_i.V)^n], per channel, clamped to [0, 1];
// Blinn-Phong replaces R.V by N.H.  Spot lights multiply f_att by the falloff (s.v_s)^e inside
// their cone; directional lights have no attenuation.  No specular where N.L <= 0.
// Consumes: frame (eye, ambient, light count), lights[].

// x^n with 0^0 = 1 (n = 0 is a constant term; GLSL's pow(0, 0) is undefined).
float power(float x, float n) {
    return n == 0.0 ? 1.0 : pow(x, n);
}

// At world point P with unit normal N, for material m.
vec3 illuminate(MaterialGpu m, vec3 P, vec3 N) {
    vec3 V = normalize(frame.eye.xyz - P);
    vec3 I = frame.ambient.rgb * m.ka.rgb;
    bool blinn = (m.mode.y & MATERIAL_BLINN) != 0u;
    for (uint k = 0u; k < frame.light_count; ++k) {
        // Fields are read one by one, only where the light's kind uses them: every load is
        // paid per lane on lavapipe.
        uint kind = lights[k].kind;
        vec3 L;
        float f = 1.0;
        if (kind == LIGHT_DIRECTIONAL) {
            L = -lights[k].direction.xyz;
        } else {
            vec3 Lv = lights[k].position.xyz - P;
            float d = length(Lv);
            if (!(d > 0.0)) continue;  // light on the surface: no direction
            L = Lv / d;
            vec3 att = lights[k].attenuation.xyz;
            f = 1.0 / (att.x + att.y * d + att.z * d * d);
            if (kind == LIGHT_SPOT) {
                vec4 axis = lights[k].direction;
                float c = dot(-L, axis.xyz);
                if (c < axis.w) continue;  // outside the cone
                f *= power(c, lights[k].intensity.w);
            }
        }
        float ndl = dot(N, L);
        if (ndl <= 0.0) continue;
        float base = blinn ? max(dot(N, normalize(L + V)), 0.0) : max(dot(2.0 * ndl * N - L, V), 0.0);
        float spec = power(base, m.ks.w);
        if (m.mode.x == SHADING_TOON) {
            // Cel bands: diffuse rounded up to the next level, specular down.
            float bands = float(m.mode.z);
            ndl = ceil(ndl * bands) / bands;
            spec = floor(spec * bands) / bands;
        }
        I += f * lights[k].intensity.rgb * (m.kd.rgb * ndl + m.ks.rgb * spec);
    }
    return clamp(I, 0.0, 1.0);
}
