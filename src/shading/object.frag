// Virtual objects: Lambert over the light parts plus ambient, darkened by the technique's
// shadow (cast by other objects and by themselves).
#ifdef FSS_OBJECT_DEFERRED
// The objects' pixels shaded once each after their surfaces were drawn (renderer.cpp, "the
// deferred object pass"): a fullscreen pass that reads what FSS_OBJECT_GBUFFER wrote, where
// drawing the triangles themselves would run the technique over a block of pixels for every
// sub-pixel triangle. Only while the maps are fresh: no vertex cache, no lattice.
// Drawn at depth 1 against the G-buffer's depth (GL_GREATER), tested before the shader runs:
// only the pixels where a surface was drawn run it.
#ifndef FSS_OBJECT_SETTLE
layout(early_fragment_tests) in;
#endif
uniform sampler2D u_gbuffer_world;   // world position
uniform sampler2D u_gbuffer_normal;  // the seen side's unit normal
uniform sampler2D u_gbuffer_albedo;  // base colour factor times texture, linear
const vec3 v_cached = vec3(0.0);
const vec3 v_direct = vec3(0.0);
#ifdef FSS_OBJECT_COARSE
// The technique's output at half resolution (object_coarse.frag, render.coarse_objects;
// docs/rendering.md, "The objects at half resolution"). The deferred pass is then two draws
// (renderer.cpp, shade_gbuffer): FSS_OBJECT_SETTLE, without the technique, writes every pixel
// the samples answer and marks it in the stencil, discarding the rest; the technique's draw
// then runs, its early stencil test passing only where the first discarded.
uniform vec3 u_eye;
// The samples' lookups: coarse_samples.glsl. Which of the four around the pixel
// (textureGather's order) were taken and lie on its surface.
bvec4 fss_coarse_on_surface(vec3 P, vec2 uv) {
  float e = distance(P, u_eye);
  vec4 d = textureGather(u_coarse_tex, uv, 3);
  return lessThanEqual(abs(d - vec4(e)), vec4(fss_surface_depth * e));
}
// The samples' answer here where all four lie on the pixel's surface and agree
// (fss_from_coarse). Beside a silhouette or a crease the pixel runs the technique: taking the
// samples of its own side alone, their weights renormalised (joint bilateral upsampling),
// raised the objects' penumbra RMSE on the mesh scenes by up to 0.029 (elephant, 16 parts,
// 0.051 -> 0.080; docs/rendering.md).
bool fss_from_object_samples(vec3 P, out float shadow, out float visibility, out float distance) {
  return all(fss_coarse_on_surface(P, fss_coarse_uv())) && fss_from_coarse(shadow, visibility, distance);
}
// Where the technique runs after all: the parts the four samples on this surface agree on
// are taken from them (fss_skip_settled_parts).
void fss_skip_object_parts(vec3 P) {
  if (all(fss_coarse_on_surface(P, fss_coarse_uv()))) fss_skip_settled_parts();
}
#endif
#else
in vec3 v_world;
in vec3 v_normal;
in vec2 v_uv;
in vec3 v_cached;  // surface.vert: all three vertices lit (x), in umbra (y); distance (z)
in vec3 v_direct;  // surface.vert: the vertices' unshadowed direct light, while cached
#endif
#ifdef FSS_OBJECT_CACHED
// While the maps are reused, for techniques dearer than a few lookups (renderer.cpp): every
// pixel's shadow from its triangle's lattice of samples (shading/surface_cache.h), or from its
// vertices where the triangle is too small to have one. No technique runs in this variant.
in vec3 v_vertex_aov;  // surface.vert: the vertices' shadow, visibility, distance
// The triangles with a lattice are drawn apart (surface_cache.h, Draw), with
// FSS_OBJECT_LATTICE: the others' shader holds none of its reads.
#ifdef FSS_OBJECT_LATTICE
layout(std430, binding = 4) readonly buffer FssLatticeMeta { uint fss_lattice_meta[]; };
// Slots of three uints (surface_cache.frag): a lattice's header, its barycentric map as two
// rows of four floats, then its samples, three half-float pairs each.
layout(std430, binding = 5) readonly buffer FssLattice { uint fss_lattice[]; };
const uint kHeaderSlots = 3u;
// Sample (i, j) of a lattice of R segments: rows of R + 1 - j samples (surface_cache.frag).
uint fss_lattice_index(uint first, int R, int i, int j) {
  return first + uint(j * (R + 1) - j * (j - 1) / 2 + i);
}
// Sample k's shadow, direct light and (unless only the composite is drawn) visibility and
// distance, weighted by w, added on.
void fss_lattice_add(uint k, float w, inout vec3 aov, inout vec3 direct) {
  vec2 a = unpackHalf2x16(fss_lattice[3u * k]), b = unpackHalf2x16(fss_lattice[3u * k + 1u]);
  direct += w * vec3(a.y, b);
#ifdef FSS_OBJECT_COMPOSITE
  aov.x += w * a.x;
#else
  aov += w * vec3(a.x, unpackHalf2x16(fss_lattice[3u * k + 2u]));
#endif
}
float fss_lattice_float(uint k) { return uintBitsToFloat(fss_lattice[k]); }
// The shadow, visibility, distance (aov) and unshadowed direct light at P on this side of
// triangle `tri`: its lattice's samples at the corners of the lattice cell P lies in, weighted
// by P's barycentric coordinates in that cell (linear across it, as the mesh colours are).
void fss_surface_cached(int tri, bool front, vec3 P, out vec3 aov, out vec3 direct) {
  uint m = fss_lattice_meta[2 * tri + (front ? 0 : 1)];
  if (m == 0u) {  // no lattice on this side (the other has one): at most kSpacing pixels
                  // long, lit or in umbra at all three vertices, or facing away
    aov = v_vertex_aov;
    direct = v_direct;
    return;
  }
  int R = int(m >> 26u);
  uint header = m & 0x3FFFFFFu;
  uint h = 3u * header;
  vec2 b = vec2(dot(vec3(fss_lattice_float(h), fss_lattice_float(h + 1u), fss_lattice_float(h + 2u)), P) +
                    fss_lattice_float(h + 3u),
                dot(vec3(fss_lattice_float(h + 4u), fss_lattice_float(h + 5u), fss_lattice_float(h + 6u)), P) +
                    fss_lattice_float(h + 7u));
  b = clamp(b, 0.0, 1.0);
  if (b.x + b.y > 1.0) b /= b.x + b.y;
  uint first = header + kHeaderSlots;
  vec2 u = b * float(R);
  int i = min(int(u.x), R - 1);
  int j = min(int(u.y), R - 1 - i);
  vec2 f = u - vec2(i, j);
  uint a, c, d;
  vec3 w;
  if (f.x + f.y <= 1.0 || i + j == R - 1) {
    // The cell (i, j), (i + 1, j), (i, j + 1); at the lattice's far edge only this one.
    f = f.x + f.y > 1.0 ? f / (f.x + f.y) : f;
    a = fss_lattice_index(first, R, i, j);
    c = fss_lattice_index(first, R, i + 1, j);
    d = fss_lattice_index(first, R, i, j + 1);
    w = vec3(1.0 - f.x - f.y, f.x, f.y);
  } else {
    // The cell (i + 1, j + 1), (i, j + 1), (i + 1, j).
    a = fss_lattice_index(first, R, i + 1, j + 1);
    c = fss_lattice_index(first, R, i, j + 1);
    d = fss_lattice_index(first, R, i + 1, j);
    w = vec3(f.x + f.y - 1.0, 1.0 - f.x, 1.0 - f.y);
  }
  aov = vec3(0.0);
  direct = vec3(0.0);
  fss_lattice_add(a, w.x, aov, direct);
  fss_lattice_add(c, w.y, aov, direct);
  fss_lattice_add(d, w.z, aov, direct);
}
#endif  // FSS_OBJECT_LATTICE
#endif  // FSS_OBJECT_CACHED
uniform vec3 u_albedo;   // linear; the base colour factor
// The base colour texture, an sRGB texture so that sampling returns linear values (glTF 2.0,
// 3.9.2: albedo = factor * texture). Untextured objects get a 1x1 white texel: exactly 1.0.
uniform sampler2D u_base_color;
uniform float u_ambient;
uniform bool u_flip_facing;     // the object's motion mirrors it: GL's facing is reversed
uniform bool u_vertex_cached;   // v_cached holds its vertices' shadow (surface.vert)
uniform bool u_composite_only;  // draw(): nobody reads the AOVs, only the colour counts
layout(location = 0) out vec4 o_color;
layout(location = 1) out vec4 o_aov;
#ifdef FSS_OBJECT_GBUFFER
layout(location = 2) out vec4 o_albedo;
#endif
void main() {
#ifdef FSS_OBJECT_DEFERRED
  ivec2 pixel = ivec2(gl_FragCoord.xy);
  vec3 P = texelFetch(u_gbuffer_world, pixel, 0).xyz;
  vec3 N = texelFetch(u_gbuffer_normal, pixel, 0).xyz;
  vec3 albedo = texelFetch(u_gbuffer_albedo, pixel, 0).rgb;
  const bool front = true;
#else
  vec3 P = v_world;
  vec3 N = normalize(v_normal);
  bool front = gl_FrontFacing != u_flip_facing;
  if (!front) N = -N;  // open scanned meshes show their inside
  vec3 albedo = u_albedo * texture(u_base_color, v_uv).rgb;
#endif
#ifdef FSS_OBJECT_GBUFFER
  // The surface alone, in floats as the forward pass has it: the deferred pass's picture is
  // the forward one's.
  o_color = vec4(P, 1.0);
  o_aov = vec4(N, 0.0);
  o_albedo = vec4(albedo, 0.0);
  return;
#endif
  float shadow, visibility, distance;
  // While the maps are reused: a triangle whose three vertices are all lit is taken as lit
  // without the technique, one whose three are all in umbra as umbra, on the side whose
  // normal the vertices were computed with (docs/rendering.md, "The shadow kept while the
  // maps are reused").
  bool cached = u_vertex_cached && front;
#ifdef FSS_OBJECT_CACHED
#ifdef FSS_OBJECT_LATTICE
  vec3 aov, direct;
  fss_surface_cached(gl_PrimitiveID, front, v_world, aov, direct);
#else
  vec3 aov = v_vertex_aov, direct = v_direct;
#endif
  // Exactly lit and exactly umbra where all three samples are (half the pixels of a lit
  // object: no rounding may move them).
  shadow = aov.x >= 0.9999 ? 1.0 : aov.x <= 0.0001 ? 0.0 : aov.x;
  visibility = aov.y >= 0.9999 ? 1.0 : aov.y <= 0.0001 ? 0.0 : aov.y;
  distance = aov.z;
#else
  // The unshadowed direct light: interpolated from the vertices while they are cached (the
  // parts and the surface stay where they were), else summed over the parts here. Only for
  // techniques of at most one lookup a part (FSS_VERTEX_DIRECT, renderer.cpp), where the sum
  // is much of a reused frame: on llvmpipe it made sampled's about 1.2x shorter and the
  // default fuzzy's about 1.1x longer (Elephant 59-60 -> 65-69 ms, 20 frames;
  // docs/benchmarks.md).
#ifdef FSS_VERTEX_DIRECT
  vec3 direct = cached ? v_direct : fss_lambert(P, N);
#else
  vec3 direct = fss_lambert(P, N);
#endif
  if (cached && v_cached.x >= 0.9999) {
    shadow = 0.0;
    visibility = 1.0;
    distance = 1.0;
  } else if (cached && v_cached.y >= 0.9999) {
    shadow = 1.0;
    visibility = 0.0;
    distance = v_cached.z;  // the vertices' blocker distance, interpolated
  } else if (u_composite_only && direct == vec3(0.0)) {
    // Facing away from every part: no shadow changes this colour.
    shadow = 1.0;
    visibility = 0.0;
    distance = 0.0;
  }
#ifdef FSS_OBJECT_SETTLE
  else if (!fss_from_object_samples(P, shadow, visibility, distance)) {
    discard;  // the technique's draw takes it
  }
#else
  else {
#ifdef FSS_OBJECT_COARSE
    fss_skip_object_parts(P);
#endif
    fss_technique(P, N, shadow, visibility, distance);
  }
#endif
#endif
  // Alpha 0: nothing of the background shows through an object (Frame::transmittance).
  o_color = vec4(albedo * (u_ambient + (1.0 - u_ambient) * direct * (1.0 - shadow)), 0.0);
  o_aov = vec4(shadow, visibility, distance, 1.0);
}
