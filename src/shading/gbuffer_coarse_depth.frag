// The receiver's half-resolution samples' depth test (renderer.cpp, coarse_pass): texel (i, j)
// takes the farthest of the G-buffer's depths over the pixels (2i..2i+1, 2j..2j+1) around its
// sample, 1 where one of them shows no object. The sample, drawn at the receiver's depth with
// GL_LESS, then runs only where the receiver may show at one of those pixels.
uniform sampler2D u_gbuffer_depth;
void main() {
  ivec2 last = textureSize(u_gbuffer_depth, 0) - 1;
  ivec2 p = 2 * ivec2(gl_FragCoord.xy);
  float d = max(max(texelFetch(u_gbuffer_depth, min(p, last), 0).r,
                    texelFetch(u_gbuffer_depth, min(p + ivec2(1, 0), last), 0).r),
                max(texelFetch(u_gbuffer_depth, min(p + ivec2(0, 1), last), 0).r,
                    texelFetch(u_gbuffer_depth, min(p + ivec2(1, 1), last), 0).r));
  gl_FragDepth = d;
}
