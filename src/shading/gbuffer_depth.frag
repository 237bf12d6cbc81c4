// The deferred object pass's depth (renderer.cpp, draw_gbuffer): the objects' seen surface's
// window depth written into the target before the receiver draws, as a depth pre-pass would,
// so that the receiver runs its technique only where it is seen. Where no object is, the
// G-buffer's cleared 1.0 fails the depth test.
uniform sampler2D u_gbuffer_depth;
void main() { gl_FragDepth = texelFetch(u_gbuffer_depth, ivec2(gl_FragCoord.xy), 0).r; }
