// Percentage-closer soft shadows (Fernando 2005, "Percentage-Closer Soft Shadows"), on each
// light's centre map:
//   1. blocker search: the depths in the region of the map that can hold blockers between the
//      point and the light (the light's cone through the near plane) are averaged;
//   2. penumbra estimate, similar triangles: w_penumbra = (d_receiver - d_blocker) / d_blocker
//      * w_light;
//   3. PCF over a disk of that width, projected back into the map.
uniform float fss_light_size[16];  // per part: light width (world units) for a positional
                                   // part; 2 tan(angular radius) for a directional one
uniform int fss_pcss_blocker_taps;
uniform int fss_pcss_filter_taps;

void fss_technique(vec3 P, vec3 N, out float shadow, out float visibility, out float distance) {
  FssAccum a = fss_accum_begin();
  vec2 size = vec2(textureSize(fss_shadow_maps, 0).xy);
  float cap = fss_max_kernel_fraction * size.x;  // widest kernel, texels
  for (int i = 0; i < fss_part_count; ++i) {
    FssPart part = fss_parts[i];
    bool persp = part.origin.w == 1.0;
    float ls = fss_light_size[min(i, 15)];
    vec2 uv;
    float ref, zr;
    float v = 1.0, zb = 0.0;
    // The whole light behind the point's tangent plane: exactly blocked, by the point's own
    // surface (visibility.glsl; the part's reach is the light's, pcf.cpp), without taps.
    if (!fss_part_blocked_behind(i, P, N, uv, ref, zr, v, zb) && fss_project(i, P, N, uv, ref, zr) &&
        ls > 0.0) {
      float n = part.params.x;
      // 1. Search region at the near plane: the light's cone towards P crosses it with width
      //    w_light (zr - n) / zr; a map texel there is params.z * n wide.
      float search = persp ? 0.5 * ls * (zr - n) / zr / (part.params.z * n)
                           : 0.5 * ls * (zr - n) / part.params.z;
      search = clamp(search, 1.0, cap);
      float zsum = 0.0;
      int count = 0;
      for (int k = 0; k < fss_pcss_blocker_taps; ++k) {
        vec2 t = uv + fss_poisson[k] * search / size;
        if (any(lessThan(t, vec2(0.0))) || any(greaterThan(t, vec2(1.0)))) continue;
        ivec2 texel = clamp(ivec2(t * size), ivec2(0), ivec2(size) - 1);
        float d = texelFetch(fss_shadow_maps, ivec3(texel, i), 0).r;
        if (d < ref) {
          zsum += fss_linear_depth(i, d);
          ++count;
        }
      }
      if (count > 0) {
        float zavg = zsum / float(count);
        // 2. Penumbra width on the receiver (world), then 3. in texels at the receiver depth.
        float wp = persp ? (zr - zavg) / zavg * ls : (zr - zavg) * ls;
        float radius = persp ? 0.5 * wp / (part.params.z * zr) : 0.5 * wp / part.params.z;
        radius = clamp(radius, 0.5, cap);
        v = fss_pcf(i, uv, ref, zr, radius, fss_pcss_filter_taps, zb);
      }
    } else if (ls == 0.0 && fss_project(i, P, N, uv, ref, zr)) {
      v = fss_pcf(i, uv, ref, zr, 0.0, 1, zb);  // a point light: the hard shadow
    }
    fss_accum_add(a, i, v, zb, zr);
  }
  fss_accum_end(a, visibility, distance);
  shadow = 1.0 - visibility;
}
