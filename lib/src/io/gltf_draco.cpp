// Draco decoding: the decoder gives points (attribute values per point, already mapped)
// and faces; integer attributes come back as floats, divided when normalized.
#include "io/gltf_draco.hpp"

#include <draco/compression/decode.h>

#include <cmath>

#include "sortboth/error.hpp"

namespace sb::detail {

DracoPrimitive decodeDracoPrimitive(const std::string& file, const std::string& what, std::span<const uint8_t> bytes,
                                    const std::map<std::string, int>& attributes) {
  draco::DecoderBuffer buffer;
  buffer.Init(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  draco::Decoder decoder;
  auto decoded = decoder.DecodeMeshFromBuffer(&buffer);
  if (!decoded.ok())
    throw LoadError(file, what + ": the Draco stream is malformed (" + decoded.status().error_msg_string() + ")");
  const std::unique_ptr<draco::Mesh> mesh = std::move(decoded).value();
  DracoPrimitive out;
  out.points = mesh->num_points();
  for (const auto& [name, id] : attributes) {
    const draco::PointAttribute* attribute = mesh->GetAttributeByUniqueId(uint32_t(id));
    if (!attribute)
      throw LoadError(file, what + ": the Draco stream has no attribute " + std::to_string(id) + " for " + name);
    const int n = attribute->num_components();
    if (n < 1 || n > 4)
      throw LoadError(file, what + ": Draco attribute " + name + " has " + std::to_string(n) + " components");
    std::vector<float>& values = out.attributes[name];
    values.resize(out.points * size_t(n));
    for (uint32_t p = 0; p < out.points; ++p) {
      if (!attribute->ConvertValue<float>(attribute->mapped_index(draco::PointIndex(p)), int8_t(n),
                                          &values[size_t(p) * size_t(n)])) {
        throw LoadError(file, what + ": Draco attribute " + name + " cannot be read as numbers");
      }
    }
    // Integer colours and weights are normalized whatever the stream says, as in accessors.
    if ((name == "COLOR_0" || name == "WEIGHTS_0") && !attribute->normalized()) {
      const draco::DataType t = attribute->data_type();
      const double max = t == draco::DT_UINT8    ? 255.0
                         : t == draco::DT_UINT16 ? 65535.0
                         : t == draco::DT_UINT32 ? 4294967295.0
                                                 : 0.0;
      if (max > 0)
        for (float& v : values) v = float(v / max);
    }
    for (float v : values)
      if (!std::isfinite(v) || (name == "JOINTS_0" && (v < 0 || v > 65535))) {
        throw LoadError(file, what + ": Draco attribute " + name + " holds a value out of range");
      }
    out.components[name] = n;
  }
  out.indices.reserve(size_t(mesh->num_faces()) * 3);
  for (uint32_t f = 0; f < mesh->num_faces(); ++f) {
    const draco::Mesh::Face& face = mesh->face(draco::FaceIndex(f));
    for (int k = 0; k < 3; ++k) {
      const uint32_t v = face[k].value();
      if (v >= out.points)
        throw LoadError(
            file, what + ": a Draco face refers to point " + std::to_string(v) + " of " + std::to_string(out.points));
      out.indices.push_back(v);
    }
  }
  return out;
}

}  // namespace sb::detail
