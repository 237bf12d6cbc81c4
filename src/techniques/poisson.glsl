// Shared by pcf and pcss: Poisson-disk filtered depth comparisons around a point projected
// into a part's shadow map (fss_project, parts.glsl). Needs parts.glsl and visibility.glsl
// (fss_poisson and fss_compare live there: the smooth_visibility feature uses them too).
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
