// The scene's objects in world space: meshes loaded or generated, placed, fitted and coloured.
#include <cmath>
#include <limits>
#include <map>

#include <fmt/format.h>
#include <glm/gtc/matrix_transform.hpp>

#include "fss/color.h"
#include "fss/error.h"
#include "fss/lights.h"
#include "fss/scene.h"

namespace fss {
namespace {


// The object's parts in object space: a mesh file's material parts, or one primitive with no
// material of its own.
Model object_space_model(const Object& o, std::map<std::filesystem::path, Model>& cache) {
  Mesh m;
  switch (o.shape) {
    case Object::Shape::Mesh: {
      auto it = cache.find(o.mesh);
      if (it == cache.end()) it = cache.emplace(o.mesh, load_model(o.mesh)).first;
      return it->second;
    }
    case Object::Shape::Sphere: m = make_sphere(o.radius); break;
    case Object::Shape::Box: m = make_box(o.size); break;
    case Object::Shape::Plane: m = make_plane(o.size.x, o.size.z); break;
  }
  m.transform(glm::translate(glm::mat4(1.0f), o.center));
  Model model;
  model.parts.push_back({std::move(m), Material{}});
  return model;
}

// R = Rz * Ry * Rx: X is applied first.
glm::mat4 rotation(const glm::vec3& degrees) {
  glm::mat4 r(1.0f);
  r = glm::rotate(r, glm::radians(degrees.z), glm::vec3(0, 0, 1));
  r = glm::rotate(r, glm::radians(degrees.y), glm::vec3(0, 1, 0));
  r = glm::rotate(r, glm::radians(degrees.x), glm::vec3(1, 0, 0));
  return r;
}

// The model matrix that scales the rotated mesh to `height` along the receiver normal n and
// stands it on the receiver plane, footprint centre under `position`. With p' = s R p + t,
// t = t_perp + alpha n: the lowest point lands on the plane when alpha = d0 - s min(n.Rp), and
// the bbox centre c of Rp projects onto the projection of `position` when
// t_perp = position_perp - s c_perp (perp: the component orthogonal to n).
glm::mat4 fit_to_receiver(const Model& model, const glm::mat4& rot, const Object& o,
                          const Scene& scene, std::size_t index) {
  const Receiver& receiver = scene.receiver;
  const glm::vec3 n = glm::normalize(receiver.normal);
  float lo = std::numeric_limits<float>::max(), hi = std::numeric_limits<float>::lowest();
  glm::vec3 bmin(std::numeric_limits<float>::max()), bmax(std::numeric_limits<float>::lowest());
  for (const auto& part : model.parts)
    for (const auto& p : part.mesh.positions) {
      const glm::vec3 q = glm::vec3(rot * glm::vec4(p, 1.0f));
      lo = std::min(lo, glm::dot(q, n));
      hi = std::max(hi, glm::dot(q, n));
      bmin = glm::min(bmin, q);
      bmax = glm::max(bmax, q);
    }
  const float extent = hi - lo;
  if (!(extent > 1e-9f * std::max(1.0f, glm::length(bmax - bmin))))
    throw InputError(fmt::format(
        "{}: object[{}].fit_height: the object has no extent along the receiver normal, so it "
        "cannot be scaled to a height",
        scene.file.string(), index));
  const float s = *o.fit_height / extent;
  const glm::vec3 c = 0.5f * (bmin + bmax);
  auto perp = [&](const glm::vec3& v) { return v - glm::dot(v, n) * n; };
  const float d0 = glm::dot(receiver.point, n);
  const glm::vec3 t = perp(o.position) - s * perp(c) + (d0 - s * lo) * n;
  return glm::translate(glm::mat4(1.0f), t) * glm::scale(glm::mat4(1.0f), glm::vec3(s)) * rot;
}

}  // namespace

SceneGeometry build_geometry(const Scene& scene) {
  SceneGeometry g;
  std::map<std::filesystem::path, Model> cache;
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    const Object& o = scene.objects[i];
    Model model = object_space_model(o, cache);
    const glm::mat4 rot = rotation(o.rotation_deg);
    glm::mat4 matrix;
    if (o.fit_height) {
      matrix = fit_to_receiver(model, rot, o, scene, i);
    } else {
      matrix = glm::translate(glm::mat4(1.0f), o.position) * rot *
               glm::scale(glm::mat4(1.0f), glm::vec3(o.scale));
    }
    const glm::vec3 color(srgb_to_linear(o.color.r), srgb_to_linear(o.color.g),
                          srgb_to_linear(o.color.b));
    for (auto& part : model.parts) {
      SceneGeometry::Item item;
      item.mesh = std::move(part.mesh);
      item.mesh.transform(matrix);
      // A colour the scene sets wins over the file's factor; the texture is kept either way
      // (the factor multiplies it, glTF 2.0 3.9.2). Parts without a material take the colour.
      item.color = part.material.from_file && !o.color_set ? part.material.base_color : color;
      item.texture = std::move(part.material.texture);
      item.cast_shadows = o.cast_shadows;
      item.object = i;
      g.items.push_back(std::move(item));
    }
  }

  std::vector<const std::vector<glm::vec3>*> casters;
  for (const auto& item : g.items)
    if (item.cast_shadows) casters.push_back(&item.mesh.positions);
  bounding_sphere(casters, g.caster_center, g.caster_radius);
  return g;
}

void bounding_sphere(std::span<const std::vector<glm::vec3>* const> sets, glm::vec3& center,
                     float& radius) {
  glm::vec3 lo(std::numeric_limits<float>::max()), hi(std::numeric_limits<float>::lowest());
  bool any = false;
  for (const auto* set : sets)
    for (const glm::vec3& p : *set) {
      lo = glm::min(lo, p);
      hi = glm::max(hi, p);
      any = true;
    }
  center = any ? 0.5f * (lo + hi) : glm::vec3(0.0f);
  float r2 = 0.0f;
  for (const auto* set : sets)
    for (const glm::vec3& p : *set) r2 = std::max(r2, glm::dot(p - center, p - center));
  radius = std::sqrt(r2);
}

Mesh receiver_mesh(const Receiver& r) {
  glm::vec3 n = glm::normalize(r.normal), u, v;
  light_axes(n, u, v);
  glm::vec3 hu = u * (0.5f * r.size.x), hv = v * (0.5f * r.size.y);
  Mesh m;
  m.positions = {r.point - hu - hv, r.point + hu - hv, r.point + hu + hv, r.point - hu + hv};
  m.normals.assign(4, n);
  // u x v = n, so (0, 1, 2) is counter-clockwise seen from the normal's side.
  m.indices = {0, 1, 2, 0, 2, 3};
  return m;
}

}  // namespace fss
