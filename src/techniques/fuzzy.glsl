// Fuzzy Soft Shadow (paper, "Fuzzy Soft Shadow"): the point's features (visibility m/n, its
// normalised distance from the occluder, and whatever else the loaded system names; generated
// from src/fuzzy/features.cpp just before this file) go through the Mamdani system, baked into
// a 2D or 3D table (one axis per feature in registry order, texel centres on the grid points
// i / (size - 1)).
#if FSS_FUZZY_DIMENSIONS == 3
uniform sampler3D fss_fuzzy_table;
#else
uniform sampler2D fss_fuzzy_table;
#endif

// Multilinear interpolation by hand from texelFetch, the same arithmetic as
// FuzzySystem::sample_table (x first, then y, then z), so the ends of the table are reproduced
// exactly.
float fss_fuzzy_lookup(FSS_FUZZY_VEC x) {
#if FSS_FUZZY_DIMENSIONS == 3
  int size = textureSize(fss_fuzzy_table, 0).x;
  vec3 t = clamp(x, 0.0, 1.0) * float(size - 1);
  ivec3 i0 = min(ivec3(floor(t)), ivec3(size - 2));
  vec3 f = t - vec3(i0);
  float c000 = texelFetch(fss_fuzzy_table, i0, 0).r;
  float c100 = texelFetch(fss_fuzzy_table, i0 + ivec3(1, 0, 0), 0).r;
  float c010 = texelFetch(fss_fuzzy_table, i0 + ivec3(0, 1, 0), 0).r;
  float c110 = texelFetch(fss_fuzzy_table, i0 + ivec3(1, 1, 0), 0).r;
  float c001 = texelFetch(fss_fuzzy_table, i0 + ivec3(0, 0, 1), 0).r;
  float c101 = texelFetch(fss_fuzzy_table, i0 + ivec3(1, 0, 1), 0).r;
  float c011 = texelFetch(fss_fuzzy_table, i0 + ivec3(0, 1, 1), 0).r;
  float c111 = texelFetch(fss_fuzzy_table, i0 + ivec3(1, 1, 1), 0).r;
  float z0 = mix(mix(c000, c100, f.x), mix(c010, c110, f.x), f.y);
  float z1 = mix(mix(c001, c101, f.x), mix(c011, c111, f.x), f.y);
  return mix(z0, z1, f.z);
#else
  int size = textureSize(fss_fuzzy_table, 0).x;
  vec2 t = clamp(x, 0.0, 1.0) * float(size - 1);
  ivec2 i0 = min(ivec2(floor(t)), ivec2(size - 2));
  vec2 f = t - vec2(i0);
  float a = texelFetch(fss_fuzzy_table, i0, 0).r;
  float b = texelFetch(fss_fuzzy_table, i0 + ivec2(1, 0), 0).r;
  float c = texelFetch(fss_fuzzy_table, i0 + ivec2(0, 1), 0).r;
  float e = texelFetch(fss_fuzzy_table, i0 + ivec2(1, 1), 0).r;
  return mix(mix(a, b, f.x), mix(c, e, f.x), f.y);
#endif
}

void fss_technique(vec3 P, vec3 N, out float shadow, out float visibility, out float distance) {
#ifdef FSS_FUZZY_ACCUM
  FssAccum a = fss_accum_parts(P, N);
#else
  // No feature the rules read needs the per-part accumulator (techniques/fuzzy.cpp): its
  // lookups are left out, and the AOVs come from the feature that made its own.
  FssAccum a = fss_accum_begin();
#endif
  FSS_FUZZY_VEC x = fss_fuzzy_features(P, N, a);
  shadow = fss_fuzzy_lookup(x);
#ifdef FSS_FUZZY_ACCUM
  fss_accum_end(a, visibility, distance);  // the AOVs: m / n and the occluder distance
#else
  visibility = fss_feature_aov_visibility;
  distance = fss_feature_aov_distance;
#endif
#ifdef FSS_FUZZY_AOV_INPUTS
  // For fitting (fis_aov = "inputs"): the system's first two inputs, in axis order.
  visibility = x[0];
  distance = x[1];
#endif
}
