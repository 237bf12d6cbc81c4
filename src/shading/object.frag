// Virtual objects: Lambert over the light parts plus ambient, darkened by the technique's
// shadow (cast by other objects and by themselves).
#ifdef FSS_OBJECT_HISTORY
// With the shadow history (while the maps are reused, shadow_history.glsl): its image stores
// must come from the visible surface only (the depth pre-pass and GL_EQUAL), and the shader
// writes no depth, so the test may run first.
layout(early_fragment_tests) in;
#endif
in vec3 v_world;
in vec3 v_normal;
in vec2 v_uv;
in vec3 v_cached;  // surface.vert: all three vertices lit (x), in umbra (y); distance (z)
in vec3 v_direct;  // surface.vert: the vertices' unshadowed direct light, while cached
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
void main() {
  vec3 N = normalize(v_normal);
  bool front = gl_FrontFacing != u_flip_facing;
  if (!front) N = -N;  // open scanned meshes show their inside
  float shadow, visibility, distance;
  // While the maps are reused: a triangle whose three vertices are all lit is taken as lit
  // without the technique, one whose three are all in umbra as umbra, on the side whose
  // normal the vertices were computed with (docs/rendering.md, "The shadow kept while the
  // maps are reused").
  bool cached = u_vertex_cached && front;
  // The unshadowed direct light: interpolated from the vertices while they are cached (the
  // parts and the surface stay where they were), else summed over the parts here. Only for
  // techniques of at most one lookup a part (FSS_VERTEX_DIRECT, renderer.cpp), where the sum
  // is much of a reused frame: on llvmpipe it made sampled's about 1.2x shorter and the
  // default fuzzy's about 1.1x longer (Elephant 59-60 -> 65-69 ms, 20 frames;
  // docs/benchmarks.md).
#ifdef FSS_VERTEX_DIRECT
  vec3 direct = cached ? v_direct : fss_lambert(v_world, N);
#else
  vec3 direct = fss_lambert(v_world, N);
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
  } else {
#ifdef FSS_OBJECT_HISTORY
    // Earlier frames' answer where one fits (shadow_history.glsl), else the technique; records
    // are kept on the side whose normal the technique ran with.
    fss_history_technique(v_world, N, front, shadow, visibility, distance);
#else
    fss_technique(v_world, N, shadow, visibility, distance);
#endif
  }
  vec3 albedo = u_albedo * texture(u_base_color, v_uv).rgb;
  // Alpha 0: nothing of the background shows through an object (Frame::transmittance).
  o_color = vec4(albedo * (u_ambient + (1.0 - u_ambient) * direct * (1.0 - shadow)), 0.0);
  o_aov = vec4(shadow, visibility, distance, 1.0);
}
