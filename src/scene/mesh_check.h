#pragma once
// Header-against-data checks of mesh files that Assimp reads leniently (src/scene/mesh_check.cpp).
#include <filesystem>

namespace fss {

// For .off and .ply files: throws InputError "FILE: cannot read mesh: ..." when the data do not
// match the header (fewer vertices or faces than declared, a face index out of range, a face of
// fewer than 3 vertices, a binary body shorter than its elements need). Other files: nothing.
void check_mesh_file(const std::filesystem::path& file);

}  // namespace fss
