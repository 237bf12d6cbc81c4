// Fills the objects' surface lattices (shading/surface_cache.h): one fragment per sample, over
// a framebuffer without attachments u_fill_width fragments wide (sample k of the draw at
// fragment (k % width, k / width)), one draw per lattice size and side, as the receiver's
// texture is filled (on llvmpipe a fill drawn as points took as long). A triangle of lattice
// size R has (R + 1)(R + 2) / 2 samples at the barycentric points (i/R, j/R), row j
// holding R + 1 - j of them (Yuksel, Keyser and House 2010, "Mesh colors"); each writes the
// technique's shadow, visibility and distance and its unshadowed direct light, at the point
// and with the interpolated normal the object pass sees there.
layout(std430, binding = 2) readonly buffer FssMeshVertices { float fss_mesh_vertices[]; };
layout(std430, binding = 3) readonly buffer FssMeshIndices { uint fss_mesh_indices[]; };
// Slots of three uints (shading/surface_cache.h, kSampleBytes): a lattice's header
// (kHeaderSlots: its barycentric map), then its samples, each three half-float pairs: shadow
// and the direct light's red, its green and blue, visibility and distance (a composite reads
// only the first two).
layout(std430, binding = 5) writeonly buffer FssLatticeOut { uint fss_lattice_out[]; };
const uint kHeaderSlots = 3u;
layout(std430, binding = 6) readonly buffer FssLatticeJobs { uint fss_lattice_jobs[]; };
uniform mat4 u_model;
uniform mat3 u_normal_matrix;
uniform int u_lattice;     // R
uniform bool u_back;       // the back side: the normal turned round
uniform uint u_job_base;   // this draw's first triangle in fss_lattice_jobs
uniform int u_fill_count;  // this draw's samples
// (u_sample_base, its first sample, and u_fill_width are declared in the preamble: the noise
// key uses them, as FSS_FILL_ID.)
vec3 fss_mesh_position(uint v) {
  return vec3(fss_mesh_vertices[8u * v], fss_mesh_vertices[8u * v + 1u], fss_mesh_vertices[8u * v + 2u]);
}
vec3 fss_mesh_normal(uint v) {
  return vec3(fss_mesh_vertices[8u * v + 3u], fss_mesh_vertices[8u * v + 4u], fss_mesh_vertices[8u * v + 5u]);
}
void main() {
  int R = u_lattice;
  int S = (R + 1) * (R + 2) / 2;
  int id = int(FSS_FILL_ID);
  if (id >= u_fill_count) return;
  int t = id / S;
  int s = id - t * S;
  int i = s, j = 0;
  while (i > R - j) {
    i -= R + 1 - j;
    ++j;
  }
  uint tri = fss_lattice_jobs[u_job_base + uint(t)];
  uint v0 = fss_mesh_indices[3u * tri], v1 = fss_mesh_indices[3u * tri + 1u],
       v2 = fss_mesh_indices[3u * tri + 2u];
  vec3 b = vec3(float(R - i - j), float(i), float(j)) / float(R);
  vec3 p0 = fss_mesh_position(v0), p1 = fss_mesh_position(v1), p2 = fss_mesh_position(v2);
  vec3 p = b.x * p0 + b.y * p1 + b.z * p2;
  vec3 n = b.x * fss_mesh_normal(v0) + b.y * fss_mesh_normal(v1) + b.z * fss_mesh_normal(v2);
  vec3 P = (u_model * vec4(p, 1.0)).xyz;
  uint header = u_sample_base + uint(t) * (kHeaderSlots + uint(S));
  if (s == 0) {
    // The header: rows r1, r2 with (b1, b2) = (dot(r1.xyz, X) + r1.w, dot(r2.xyz, X) + r2.w)
    // the barycentric coordinates of a world point X on the triangle, X = P0 + b1 e0 + b2 e1
    // (the dual basis of the edges, from their Gram matrix).
    vec3 P0 = (u_model * vec4(p0, 1.0)).xyz;
    vec3 e0 = (u_model * vec4(p1, 1.0)).xyz - P0;
    vec3 e1 = (u_model * vec4(p2, 1.0)).xyz - P0;
    float d00 = dot(e0, e0), d01 = dot(e0, e1), d11 = dot(e1, e1);
    float den = max(d00 * d11 - d01 * d01, 1e-30);
    vec3 r1 = (d11 * e0 - d01 * e1) / den, r2 = (d00 * e1 - d01 * e0) / den;
    uint h = 3u * header;
    fss_lattice_out[h] = floatBitsToUint(r1.x);
    fss_lattice_out[h + 1u] = floatBitsToUint(r1.y);
    fss_lattice_out[h + 2u] = floatBitsToUint(r1.z);
    fss_lattice_out[h + 3u] = floatBitsToUint(-dot(r1, P0));
    fss_lattice_out[h + 4u] = floatBitsToUint(r2.x);
    fss_lattice_out[h + 5u] = floatBitsToUint(r2.y);
    fss_lattice_out[h + 6u] = floatBitsToUint(r2.z);
    fss_lattice_out[h + 7u] = floatBitsToUint(-dot(r2, P0));
  }
  vec3 N = normalize(u_normal_matrix * n);
  if (u_back) N = -N;
  float shadow, visibility, distance;
  fss_technique(P, N, shadow, visibility, distance);
  uint o = header + kHeaderSlots + uint(s);
  vec3 direct = fss_lambert(P, N);
  fss_lattice_out[3u * o] = packHalf2x16(vec2(shadow, direct.r));
  fss_lattice_out[3u * o + 1u] = packHalf2x16(direct.gb);
  fss_lattice_out[3u * o + 2u] = packHalf2x16(vec2(visibility, distance));
}
