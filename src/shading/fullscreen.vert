// A triangle that covers the viewport; v_uv has y = 0 at the bottom.
out vec2 v_uv;
void main() {
  vec2 p = vec2((gl_VertexID << 1) & 2, gl_VertexID & 2);
  v_uv = p;
#ifdef FSS_FULLSCREEN_FAR
  // At the far plane (window depth 1 under the default depth range): renderer.cpp's deferred
  // shading pass, tested GL_GREATER against the G-buffer's depth.
  gl_Position = vec4(p * 2.0 - 1.0, 1.0, 1.0);
#else
  gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0);
#endif
}
