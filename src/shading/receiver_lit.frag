// The plane receiver outside the window rectangle that its shadow region projects into
// (renderer.cpp, draw_lit_receiver): lit there whatever the technique (receiver.frag gives
// shadow 0, visibility 1, distance 1 outside the region), so no technique's shader runs over
// it. The colour attachment is masked off for this draw: the photo times an attenuation of 1
// is the photo. What it writes is the receiver's depth and its AOV.
layout(location = 0) out vec4 o_color;
layout(location = 1) out vec4 o_aov;  // shadow, visibility, distance, mask
void main() {
  o_color = vec4(1.0);
  o_aov = vec4(0.0, 1.0, 1.0, 1.0);
}
