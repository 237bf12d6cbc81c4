// The deferred object pass's last step (renderer.cpp, draw_deferred_objects): the objects'
// shaded pixels (object.frag, FSS_OBJECT_DEFERRED) into the target, after the receiver, at
// their surface's depth, so that the depth test keeps the receiver where it lies in front.
uniform sampler2D u_gbuffer_depth;
uniform sampler2D u_shaded_color;
uniform sampler2D u_shaded_aov;
layout(location = 0) out vec4 o_color;
layout(location = 1) out vec4 o_aov;
void main() {
  ivec2 pixel = ivec2(gl_FragCoord.xy);
  float depth = texelFetch(u_gbuffer_depth, pixel, 0).r;
  if (depth == 1.0) discard;  // no object here
  gl_FragDepth = depth;
  o_color = texelFetch(u_shaded_color, pixel, 0);
  o_aov = texelFetch(u_shaded_aov, pixel, 0);
}
