// Light parts as the shaders see them (std430; mirrors PartGpu in shadow_maps.h).
struct FssPart {
  mat4 view_proj;   // world -> the part's shadow-map clip space
  vec4 origin;      // xyz: part position (perspective) or shadow-camera eye (orthographic);
                    // w: 1 perspective, 0 orthographic (a directional part)
  vec4 forward;     // xyz: unit view axis of the shadow camera; w: the part's weight
  vec4 params;      // x: near, y: far, z: texel size per unit depth (perspective) or texel
                    // size (orthographic), w: length that normalises distances of an
                    // orthographic part (the casters' bounding diameter); for a perspective
                    // part the radius about origin that holds its sub-light (negative:
                    // unknown; LightPart::sub_light_reach)
  vec4 color;       // rgb: linear colour of the light it belongs to; w: the width of the
                    // part's sub-light (world units; per unit distance if orthographic)
  vec4 cell;        // a rectangular sub-light's half axes in the part's view plane (xy, zw;
                    // world units), zero for other parts (shadow_maps.h, PartGpu::cell)
  vec4 cell_offset; // xy: the centre of the part's cell minus the part, in its view plane
                    // (world units; per unit distance if orthographic); zero on a grid
};
layout(std430, binding = 0) readonly buffer FssParts { FssPart fss_parts[]; };

// World point P in part i's shadow-map clip space. The shadow-map pass draws the casters with
// it and every lookup projects the receiving point with it, so the two agree exactly.
vec4 fss_part_clip(int i, vec3 P) { return fss_parts[i].view_proj * vec4(P, 1.0); }

uniform float fss_normal_offset;  // in texels at the point's depth

// Where the receiving point P (normal N) looks part i up: uv in its map, the window depth `ref`
// to compare the map's depths with, and the linear depth `zr` along the view axis. P first
// moves along N by the normal offset (texel size at its depth, times the offset in texels), so
// that a lit surface never falls behind its own depth samples; zr is the moved point's. Beyond
// the far plane `ref` is the far plane: a caster in front still blocks. False behind the light
// or before the near plane; uv may be outside [0, 1] (outside the map).
bool fss_project(int i, vec3 P, vec3 N, out vec2 uv, out float ref, out float zr) {
  FssPart part = fss_parts[i];
  float z = dot(P - part.origin.xyz, part.forward.xyz);
  float texel = part.params.z * (part.origin.w == 1.0 ? max(z, 0.0) : 1.0);
  vec3 Q = P + N * (fss_normal_offset * texel);
  vec4 clip = fss_part_clip(i, Q);
  vec3 ndc = clip.xyz / clip.w;
  uv = ndc.xy * 0.5 + 0.5;
  zr = dot(Q - part.origin.xyz, part.forward.xyz);
  ref = min(ndc.z * 0.5 + 0.5, 1.0);
  return clip.w > 0.0 && ndc.z >= -1.0;
}
