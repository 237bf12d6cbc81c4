// Depth pre-pass of the objects: depth only (colour writes are masked off), so that the
// shading pass runs the technique once per visible pixel and never under the objects (on the
// receiver they hide) or on their hidden sides. A mesh of many sub-pixel triangles otherwise
// shades every layer the rasteriser meets.
void main() {}
