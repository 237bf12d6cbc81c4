layout(triangles) in;
layout(triangle_strip, max_vertices = 3) out;
in vec3 v_world[];
flat in int v_layer[];
void main() {
  for (int i = 0; i < 3; ++i) {
    gl_Layer = v_layer[0];
    gl_Position = fss_part_clip(v_layer[0], v_world[i]);
    EmitVertex();
  }
  EndPrimitive();
}
