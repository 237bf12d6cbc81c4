// Virtual objects: Lambert over the light parts plus ambient, darkened by the technique's
// shadow (cast by other objects and by themselves).
in vec3 v_world;
in vec3 v_normal;
in vec2 v_uv;
uniform vec3 u_albedo;   // linear; the base colour factor
// The base colour texture, an sRGB texture so that sampling returns linear values (glTF 2.0,
// 3.9.2: albedo = factor * texture). Untextured objects get a 1x1 white texel: exactly 1.0.
uniform sampler2D u_base_color;
uniform float u_ambient;
layout(location = 0) out vec4 o_color;
layout(location = 1) out vec4 o_aov;
void main() {
  vec3 N = normalize(v_normal);
  if (!gl_FrontFacing) N = -N;  // open scanned meshes show their inside
  float shadow, visibility, distance;
  fss_technique(v_world, N, shadow, visibility, distance);
  vec3 direct = vec3(0.0);
  for (int i = 0; i < fss_part_count; ++i) {
    FssPart p = fss_parts[i];
    vec3 L = p.origin.w == 1.0 ? normalize(p.origin.xyz - v_world) : -p.forward.xyz;
    direct += p.forward.w * p.color.rgb * max(dot(N, L), 0.0);
  }
  vec3 albedo = u_albedo * texture(u_base_color, v_uv).rgb;
  o_color = vec4(albedo * (u_ambient + (1.0 - u_ambient) * direct * (1.0 - shadow)), 1.0);
  o_aov = vec4(shadow, visibility, distance, 1.0);
}
