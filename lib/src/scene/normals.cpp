// Vertex normals for meshes that come without them.
#include <cmath>

#include "sortboth/scene.hpp"

namespace sb {

void computeVertexNormals(std::vector<Vertex>& vertices, const std::vector<uint32_t>& indices, uint32_t firstVertex,
                          uint32_t firstIndex) {
  for (size_t v = firstVertex; v < vertices.size(); ++v) vertices[v].normal = glm::vec3(0.0f);
  for (size_t i = firstIndex; i + 2 < indices.size(); i += 3) {
    Vertex& a = vertices[indices[i]];
    Vertex& b = vertices[indices[i + 1]];
    Vertex& c = vertices[indices[i + 2]];
    // The cross product's length is twice the area: larger faces weigh more.
    const glm::vec3 n = glm::cross(b.position - a.position, c.position - a.position);
    a.normal += n;
    b.normal += n;
    c.normal += n;
  }
  for (size_t v = firstVertex; v < vertices.size(); ++v) {
    const float length = glm::length(vertices[v].normal);
    vertices[v].normal = length > 0.0f && std::isfinite(length) ? vertices[v].normal / length : glm::vec3(0, 0, 1);
  }
}

}  // namespace sb
