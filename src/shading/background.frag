// The photograph (an sRGB texture: sampling decodes to linear, the framebuffer re-encodes).
in vec2 v_uv;
uniform sampler2D u_photo;
layout(location = 0) out vec4 o_color;
layout(location = 1) out vec4 o_aov;
void main() {
#ifdef FSS_BACKGROUND_EXACT
  // The target is the photo's size: the pixel's own texel, one fetch and no filtering. The
  // bilinear lookup at the interpolated uv cost llvmpipe 1.7 of this pass's 5.7 ms at
  // 1280x720.
  o_color = vec4(texelFetch(u_photo, ivec2(gl_FragCoord.xy), 0).rgb, 1.0);
#else
  o_color = vec4(texture(u_photo, v_uv).rgb, 1.0);
#endif
  o_aov = vec4(0.0);
}
