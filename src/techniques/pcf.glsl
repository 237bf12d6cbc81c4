// Percentage-closer filtering with a fixed 16-tap Poisson disk of fss_pcf_radius texels on
// each light's centre map: a constant-width blur of the hard shadow.
uniform float fss_pcf_radius;

void fss_technique(vec3 P, vec3 N, out float shadow, out float visibility, out float distance) {
  FssAccum a = fss_accum_begin();
  for (int i = 0; i < fss_part_count; ++i) {
    vec2 uv;
    float ref, zr, zb;
    float v = 1.0;
    // The whole light behind the point's tangent plane: exactly blocked (visibility.glsl).
    if (!fss_part_blocked_behind(i, P, N, uv, ref, zr, v, zb) && fss_project(i, P, N, uv, ref, zr))
      v = fss_pcf(i, uv, ref, zr, fss_pcf_radius, 16, zb);
    fss_accum_add(a, i, v, zb, zr);
  }
  fss_accum_end(a, visibility, distance);
  shadow = 1.0 - visibility;
}
