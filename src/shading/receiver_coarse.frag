// The plane receiver's technique at half the picture's resolution (render.coarse_receiver;
// docs/rendering.md, "The receiver at half resolution"). Texel (i, j) holds the technique's
// output where the camera ray through the corner shared by the full-resolution pixels
// (2i .. 2i + 1, 2j .. 2j + 1) meets the plane: the point their bilinear lookup is centred on.
// receiver.frag interpolates these where the four around a pixel agree and runs the technique
// itself elsewhere (edges, contacts, the receiver's border), as mixed-resolution rendering
// does (Yang, Sander and Lawrence 2008, "Geometry-aware framebuffer level of detail").
// Drawn as the receiver's plane against the objects' depth where they are drawn first
// (renderer.cpp, coarse_pass): tested before the shader, which writes no depth and never
// discards, so that a block of samples only objects show runs nothing.
layout(early_fragment_tests) in;
uniform mat4 u_clip_to_world;  // inverse(proj * view)
uniform vec2 u_full_size;      // the full-resolution picture, pixels
uniform vec3 u_plane_point, u_plane_normal;
// The rectangle and the shadow region: receiver_plane.glsl.
// Shadow, visibility, distance; a shadow of -2 where there is no sample (the ray misses the
// receiver), so that receiver.frag's one gather of the shadows also says whether all four hit.
layout(location = 0) out vec4 o_coarse;
// The parts that came out exactly lit (x) and exactly blocked (y) here, one bit a part
// (visibility.glsl, fss_parts_lit); none where there is no sample, every part lit outside the
// shadow region.
layout(location = 1) out uvec2 o_parts;
void main() {
  vec2 ndc = (2.0 * gl_FragCoord.xy) / u_full_size * 2.0 - 1.0;
  vec4 a = u_clip_to_world * vec4(ndc, -1.0, 1.0);
  vec4 b = u_clip_to_world * vec4(ndc, 1.0, 1.0);
  vec3 o = a.xyz / a.w, dir = b.xyz / b.w - o;
  float den = dot(dir, u_plane_normal);
  float t = abs(den) > 1e-12 ? dot(u_plane_point - o, u_plane_normal) / den : -1.0;
  o_coarse = vec4(-2.0, 1.0, 1.0, 1.0);
  o_parts = uvec2(0u);
  if (t < 0.0 || t > 1.0) return;  // the ray misses the plane between near and far
  vec3 P = o + t * dir;
  if (any(lessThan(fss_inside_rect(P), vec2(0.0)))) return;
  if (fss_outside_region(fss_region_coords(P))) {
    o_coarse = vec4(0.0, 1.0, 1.0, 1.0);  // what the technique gives there (receiver.frag)
    o_parts = uvec2(0xFFFFFFFFu, 0u);
    return;
  }
  float shadow, visibility, distance;
  fss_technique(P, u_plane_normal, shadow, visibility, distance);
  o_coarse = vec4(shadow, visibility, distance, 1.0);
  o_parts = uvec2(fss_parts_lit, fss_parts_blocked);
}
