// Shared by pcf and pcss: Poisson-disk filtered depth comparisons around a point projected
// into a part's shadow map (fss_project, parts.glsl). Needs parts.glsl and visibility.glsl.
uniform vec2 fss_poisson[64];  // best-candidate points in the unit disk (poisson.cpp)

// One bilinear 2x2 comparison at uv (1 = lit; outside the map = lit, the frustum holds every
// caster), with the bilinear weight `wb` of the blocking texels and their weighted linear
// depth sum `zb`.
float fss_compare(int i, vec2 uv, float ref, inout float zb, inout float wb) {
  if (any(lessThan(uv, vec2(0.0))) || any(greaterThan(uv, vec2(1.0)))) return 1.0;
  vec2 size = vec2(textureSize(fss_shadow_maps, 0).xy);
  vec2 f = fract(uv * size - 0.5);
  vec4 d = textureGather(fss_shadow_maps, vec3(uv, float(i)), 0);
  vec4 lit = vec4(greaterThanEqual(d, vec4(ref)));
  if (all(equal(lit, vec4(1.0)))) return 1.0;
  vec4 w = vec4((1.0 - f.x) * f.y, f.x * f.y, f.x * (1.0 - f.y), (1.0 - f.x) * (1.0 - f.y));
  vec4 bw = w * (1.0 - lit);
  zb += dot(bw, vec4(fss_linear_depth(i, d.x), fss_linear_depth(i, d.y),
                     fss_linear_depth(i, d.z), fss_linear_depth(i, d.w)));
  wb += dot(bw, vec4(1.0));
  if (all(equal(lit, vec4(0.0)))) return 0.0;
  return dot(w, lit);
}

// Percentage-closer filtering (Reeves et al. 1987) over `taps` Poisson points in a disk of
// `radius` texels: the lit fraction, and the mean linear depth of the blockers seen (zr when
// none).
float fss_pcf(int i, vec2 uv, float ref, float zr, float radius, int taps, out float blocker) {
  vec2 size = vec2(textureSize(fss_shadow_maps, 0).xy);
  float lit = 0.0, zb = 0.0, wb = 0.0;
  for (int k = 0; k < taps; ++k) lit += fss_compare(i, uv + fss_poisson[k] * radius / size, ref, zb, wb);
  blocker = wb > 0.0 ? zb / wb : zr;
  return lit / float(taps);  // exactly 1 when every tap is lit
}
