// The objects' technique at half the picture's resolution, from their G-buffer
// (render.coarse_objects; docs/rendering.md, "The objects at half resolution"). Texel (i, j)
// holds the technique's output at the mean of the surface points of the pixels
// (2i .. 2i + 1, 2j .. 2j + 1), with their mean normal: the point their bilinear lookup is
// centred on, as for the receiver's samples (receiver_coarse.frag). object.frag's deferred
// pass interpolates these where the four around a pixel agree and lie on its own surface, and
// runs the technique itself elsewhere: mixed-resolution shading with a geometric test as in
// Yang, Sander and Lawrence 2008 ("Geometry-aware framebuffer level of detail").
// Drawn at depth 1 against the farthest G-buffer depth of those four pixels (GL_GREATER,
// gbuffer_coarse_depth.frag), tested before the shader: a sample runs only where all four
// show an object.
layout(early_fragment_tests) in;
uniform sampler2D u_gbuffer_world;
uniform sampler2D u_gbuffer_normal;
uniform vec3 u_eye;              // the camera's position: the samples' surface key
uniform bool u_composite_only;   // draw(): a sample facing away from every part is not needed
// The four pixels lie on one smooth surface where their distances from the eye differ from
// their mean by at most fss_surface_depth of it (coarse_samples.glsl) and their normals by at
// most about 25 degrees from their mean: a block across a silhouette or a crease takes no
// sample.
const float kSurfaceCos = 0.9;
// Shadow, visibility, distance, and the sample's distance from the eye (object.frag keeps
// the samples off pixels of another surface); a shadow of -2 where there is no sample.
layout(location = 0) out vec4 o_coarse;
// The parts that came out exactly lit (x) and exactly blocked (y) here, one bit a part
// (visibility.glsl, fss_parts_lit); none where there is no sample.
layout(location = 1) out uvec2 o_parts;
void main() {
  o_coarse = vec4(-2.0, 1.0, 1.0, 0.0);
  o_parts = uvec2(0u);
  ivec2 last = textureSize(u_gbuffer_world, 0) - 1;
  ivec2 p = 2 * ivec2(gl_FragCoord.xy);
  vec3 P[4], N[4];
  ivec2 offsets[4] = ivec2[4](ivec2(0, 0), ivec2(1, 0), ivec2(0, 1), ivec2(1, 1));
  vec3 mean = vec3(0.0), normal = vec3(0.0);
  float dist = 0.0;
  for (int k = 0; k < 4; ++k) {
    ivec2 q = min(p + offsets[k], last);
    P[k] = texelFetch(u_gbuffer_world, q, 0).xyz;
    N[k] = texelFetch(u_gbuffer_normal, q, 0).xyz;
    mean += 0.25 * P[k];
    normal += N[k];
    dist += 0.25 * distance(P[k], u_eye);
  }
  normal = normalize(normal);
  for (int k = 0; k < 4; ++k)
    if (abs(distance(P[k], u_eye) - dist) > fss_surface_depth * dist || dot(N[k], normal) < kSurfaceCos)
      return;
  if (u_composite_only && fss_lambert(mean, normal) == vec3(0.0)) return;
  float shadow, visibility, dist_out;
  fss_technique(mean, normal, shadow, visibility, dist_out);
  o_coarse = vec4(shadow, visibility, dist_out, dist);
  o_parts = uvec2(fss_parts_lit, fss_parts_blocked);
}
