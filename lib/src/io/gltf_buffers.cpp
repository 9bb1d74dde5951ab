// GltfBuffers: accessors of every component type, strided, sparse and meshopt-compressed.
#include "io/gltf_buffers.hpp"

#include <meshoptimizer.h>

#include <algorithm>
#include <atomic>
#include <cstring>
#include <exception>
#include <mutex>
#include <thread>

#include "sortboth/error.hpp"

namespace sb::detail {
namespace {

// A decoded view larger than this is refused (a hostile count would otherwise allocate it).
constexpr uint64_t kMaxDecodedBytes = uint64_t{1} << 31;

int intOf(const tinygltf::Value& object, const char* key, int fallback) {
  if (!object.Has(key)) return fallback;
  const tinygltf::Value& v = object.Get(key);
  if (!v.IsNumber() && !v.IsInt()) return -1;
  const double d = v.GetNumberAsDouble();
  return d >= 0 && d <= double(INT32_MAX) ? int(d) : -1;  // negative and huge are both invalid here
}

std::string stringOf(const tinygltf::Value& object, const char* key, const char* fallback) {
  if (!object.Has(key)) return fallback;
  const tinygltf::Value& v = object.Get(key);
  return v.IsString() ? v.Get<std::string>() : std::string();
}

float toFloat(const uint8_t* p, int componentType, bool normalized) {
  switch (componentType) {
    case TINYGLTF_COMPONENT_TYPE_FLOAT: {
      float v;
      std::memcpy(&v, p, 4);
      return v;
    }
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
      const auto v = static_cast<int8_t>(p[0]);
      return normalized ? std::max(float(v) / 127.0f, -1.0f) : float(v);
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return normalized ? float(p[0]) / 255.0f : float(p[0]);
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
      int16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? std::max(float(v) / 32767.0f, -1.0f) : float(v);
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      uint16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? float(v) / 65535.0f : float(v);
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
      uint32_t v;
      std::memcpy(&v, p, 4);
      return normalized ? float(double(v) / 4294967295.0) : float(v);
    }
    default:
      return 0.0f;
  }
}

std::string typeName(int componentType) {
  switch (componentType) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
      return "byte";
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return "unsigned byte";
    case TINYGLTF_COMPONENT_TYPE_SHORT:
      return "short";
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
      return "unsigned short";
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
      return "unsigned int";
    case TINYGLTF_COMPONENT_TYPE_FLOAT:
      return "float";
    default:
      return "component type " + std::to_string(componentType);
  }
}

}  // namespace

size_t gltfComponentSize(int componentType) {
  switch (componentType) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
      return 2;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT:
      return 4;
    default:
      return 0;
  }
}

int gltfComponentCount(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR:
      return 1;
    case TINYGLTF_TYPE_VEC2:
      return 2;
    case TINYGLTF_TYPE_VEC3:
      return 3;
    case TINYGLTF_TYPE_VEC4:
      return 4;
    case TINYGLTF_TYPE_MAT2:
      return 4;
    case TINYGLTF_TYPE_MAT3:
      return 9;
    case TINYGLTF_TYPE_MAT4:
      return 16;
    default:
      return 0;
  }
}

GltfBuffers::GltfBuffers(std::string file, const tinygltf::Model& model) : file_(std::move(file)), model_(model) {
  std::vector<std::pair<int, const tinygltf::Value*>> compressed;
  for (size_t v = 0; v < model_.bufferViews.size(); ++v) {
    const auto& extensions = model_.bufferViews[v].extensions;
    for (const char* name : {"EXT_meshopt_compression", "KHR_meshopt_compression"}) {
      if (const auto ext = extensions.find(name); ext != extensions.end())
        compressed.emplace_back(int(v), &ext->second);
    }
  }
  uint64_t total = 0;  // one budget for every decoded view: a tiny file may claim gigabytes
  for (const auto& [v, ext] : compressed) {
    total += uint64_t(std::max(intOf(*ext, "count", 0), 0)) * uint64_t(std::max(intOf(*ext, "byteStride", 0), 0));
    if (total > kMaxDecodedBytes)
      fail("its EXT_meshopt_compression views would decode to more than " + std::to_string(kMaxDecodedBytes) +
           " bytes");
  }
  std::vector<std::vector<uint8_t>> out(compressed.size());
  forEachInParallel(compressed.size(),
                    [&](size_t i) { out[i] = decodeMeshopt(compressed[i].first, *compressed[i].second); });
  for (size_t i = 0; i < compressed.size(); ++i) decoded_[compressed[i].first] = std::move(out[i]);
}

void forEachInParallel(size_t count, const std::function<void(size_t)>& work) {
  const size_t threads = std::min<size_t>(count, std::max(1u, std::thread::hardware_concurrency()));
  if (threads <= 1) {
    for (size_t i = 0; i < count; ++i) work(i);
    return;
  }
  std::atomic<size_t> next{0};
  std::mutex failureMutex;
  std::exception_ptr failure;
  std::vector<std::thread> pool;
  for (size_t t = 0; t < threads; ++t) {
    pool.emplace_back([&] {
      for (size_t i = next++; i < count; i = next++) {
        try {
          work(i);
        } catch (...) {
          std::lock_guard lock(failureMutex);
          if (!failure) failure = std::current_exception();
        }
      }
    });
  }
  for (std::thread& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
}

void GltfBuffers::fail(const std::string& problem) const { throw LoadError(file_, problem); }

std::vector<uint8_t> GltfBuffers::decodeMeshopt(int v, const tinygltf::Value& ext) const {
  const std::string what = "buffer view " + std::to_string(v) + " (EXT_meshopt_compression)";
  if (!ext.IsObject()) fail(what + ": the extension is not an object");
  const int buffer = intOf(ext, "buffer", -1), offset = intOf(ext, "byteOffset", 0),
            length = intOf(ext, "byteLength", -1);
  const int stride = intOf(ext, "byteStride", -1), count = intOf(ext, "count", -1);
  const std::string mode = stringOf(ext, "mode", ""), filter = stringOf(ext, "filter", "NONE");
  if (buffer < 0 || buffer >= int(model_.buffers.size())) fail(what + " refers to a missing buffer");
  if (offset < 0 || length < 0 || stride <= 0 || count < 0)
    fail(what + ": byteOffset, byteLength, byteStride or count is missing or negative");
  const std::vector<unsigned char>& source = model_.buffers[size_t(buffer)].data;
  if (uint64_t(offset) + uint64_t(length) > source.size())
    fail(what + " reads past the end of buffer " + std::to_string(buffer));
  const uint64_t bytes = uint64_t(count) * uint64_t(stride);
  if (bytes > kMaxDecodedBytes) fail(what + " would decode to " + std::to_string(bytes) + " bytes");
  if (bytes != model_.bufferViews[size_t(v)].byteLength) {
    fail(what + " decodes to " + std::to_string(bytes) + " bytes, its view holds " +
         std::to_string(model_.bufferViews[size_t(v)].byteLength));
  }
  std::vector<uint8_t> out(bytes);
  const unsigned char* src = source.data() + offset;
  int status = -1;
  if (mode == "ATTRIBUTES") {
    if (stride % 4 != 0 || stride > 256)
      fail(what + ": attribute stride " + std::to_string(stride) + " is not a multiple of 4 up to 256");
    status = meshopt_decodeVertexBuffer(out.data(), size_t(count), size_t(stride), src, size_t(length));
  } else if (mode == "TRIANGLES" || mode == "INDICES") {
    if (stride != 2 && stride != 4) fail(what + ": index stride " + std::to_string(stride) + " is neither 2 nor 4");
    if (mode == "TRIANGLES" && count % 3 != 0) fail(what + ": a triangle index count that is not a multiple of 3");
    status = mode == "TRIANGLES"
                 ? meshopt_decodeIndexBuffer(out.data(), size_t(count), size_t(stride), src, size_t(length))
                 : meshopt_decodeIndexSequence(out.data(), size_t(count), size_t(stride), src, size_t(length));
  } else {
    fail(what + ": unknown mode '" + mode + "'");
  }
  if (status != 0) fail(what + ": the compressed data is malformed (meshopt error " + std::to_string(status) + ")");
  if (filter == "OCTAHEDRAL") {
    if (stride != 4 && stride != 8) fail(what + ": the octahedral filter needs a stride of 4 or 8");
    meshopt_decodeFilterOct(out.data(), size_t(count), size_t(stride));
  } else if (filter == "QUATERNION") {
    if (stride != 8) fail(what + ": the quaternion filter needs a stride of 8");
    meshopt_decodeFilterQuat(out.data(), size_t(count), size_t(stride));
  } else if (filter == "EXPONENTIAL") {
    if (stride % 4 != 0) fail(what + ": the exponential filter needs a stride that is a multiple of 4");
    meshopt_decodeFilterExp(out.data(), size_t(count), size_t(stride));
  } else if (filter != "NONE") {
    fail(what + ": unknown filter '" + filter + "'");
  }
  return out;
}

std::pair<const uint8_t*, size_t> GltfBuffers::bufferView(int v, const std::string& what) const {
  if (v < 0 || v >= int(model_.bufferViews.size())) fail(what + " has no valid buffer view");
  if (const auto d = decoded_.find(v); d != decoded_.end()) return {d->second.data(), d->second.size()};
  const tinygltf::BufferView& bv = model_.bufferViews[size_t(v)];
  if (bv.buffer < 0 || bv.buffer >= int(model_.buffers.size())) fail(what + " refers to a missing buffer");
  const tinygltf::Buffer& buffer = model_.buffers[size_t(bv.buffer)];
  if (bv.byteOffset > buffer.data.size() || bv.byteLength > buffer.data.size() - bv.byteOffset)
    fail(what + " reads past the end of its buffer");
  return {buffer.data.data() + bv.byteOffset, bv.byteLength};
}

GltfBuffers::Raw GltfBuffers::raw(int a, const std::string& what) const {
  if (a < 0 || a >= int(model_.accessors.size())) fail(what + " refers to a missing accessor");
  const tinygltf::Accessor& acc = model_.accessors[size_t(a)];
  Raw r{.componentType = acc.componentType,
        .components = gltfComponentCount(acc.type),
        .normalized = acc.normalized,
        .count = acc.count};
  const size_t size = gltfComponentSize(acc.componentType);
  const size_t element = size * size_t(std::max(r.components, 0));
  if (element == 0) fail(what + " has an unsupported component type or shape");
  if (acc.count > kMaxDecodedBytes / element) fail(what + " has " + std::to_string(acc.count) + " elements, too many");
  r.bytes.assign(acc.count * element, 0);  // an accessor without a view is all zeros (then sparse)
  if (acc.bufferView >= 0) {
    const auto [data, length] = bufferView(acc.bufferView, what);
    const tinygltf::BufferView& bv = model_.bufferViews[size_t(acc.bufferView)];
    const size_t stride = bv.byteStride ? bv.byteStride : element;
    if (stride < element || stride > 252)
      fail(what + ": byte stride " + std::to_string(stride) + " is not between an element and 252");
    const uint64_t span =
        acc.count == 0 ? 0 : uint64_t{stride} * (acc.count - 1) + element;  // count and stride are bounded
    if (acc.byteOffset > length || span > length - acc.byteOffset) fail(what + " reads past the end of its buffer");
    for (size_t i = 0; i < acc.count; ++i)
      std::memcpy(r.bytes.data() + i * element, data + acc.byteOffset + i * stride, element);
  }
  if (acc.sparse.isSparse) {
    const auto& s = acc.sparse;
    if (s.count < 1 || uint64_t(s.count) > acc.count) fail(what + ": a sparse count of " + std::to_string(s.count));
    const size_t indexSize = gltfComponentSize(s.indices.componentType);
    if (indexSize == 0 || s.indices.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT ||
        s.indices.componentType == TINYGLTF_COMPONENT_TYPE_BYTE ||
        s.indices.componentType == TINYGLTF_COMPONENT_TYPE_SHORT) {
      fail(what + ": sparse indices must be unsigned byte, short or int");
    }
    const auto [indexData, indexLength] = bufferView(s.indices.bufferView, what + " (sparse indices)");
    const auto [valueData, valueLength] = bufferView(s.values.bufferView, what + " (sparse values)");
    if (s.indices.byteOffset < 0 || s.values.byteOffset < 0 ||
        uint64_t(s.indices.byteOffset) + uint64_t(s.count) * indexSize > indexLength ||
        uint64_t(s.values.byteOffset) + uint64_t(s.count) * element > valueLength) {
      fail(what + ": its sparse indices or values read past the end of their buffer views");
    }
    int64_t previous = -1;
    for (int k = 0; k < s.count; ++k) {
      uint32_t index = 0;
      std::memcpy(&index, indexData + s.indices.byteOffset + size_t(k) * indexSize, indexSize);  // little-endian
      if (index >= acc.count || int64_t(index) <= previous) {
        fail(what + ": sparse index " + std::to_string(index) + " is out of range or out of order");
      }
      previous = index;
      std::memcpy(r.bytes.data() + size_t(index) * element, valueData + s.values.byteOffset + size_t(k) * element,
                  element);
    }
  }
  return r;
}

AccessorReader AccessorReader::overFloats(const std::vector<float>& values, int components) {
  AccessorReader r;
  r.data_ = reinterpret_cast<const uint8_t*>(values.data());
  r.componentType_ = TINYGLTF_COMPONENT_TYPE_FLOAT;
  r.components_ = components;
  r.componentSize_ = 4;
  r.stride_ = 4 * size_t(components);
  r.count_ = components > 0 ? values.size() / size_t(components) : 0;
  return r;
}

AccessorReader AccessorReader::overIntegers(const std::vector<uint32_t>& values) {
  AccessorReader r;
  r.data_ = reinterpret_cast<const uint8_t*>(values.data());
  r.componentType_ = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
  r.components_ = 1;
  r.componentSize_ = 4;
  r.stride_ = 4;
  r.count_ = values.size();
  return r;
}

float AccessorReader::component(size_t i, int c) const {
  return toFloat(data_ + i * stride_ + size_t(c) * componentSize_, componentType_, normalized_);
}

uint32_t AccessorReader::integer(size_t i, int c) const {
  const uint8_t* p = data_ + i * stride_ + size_t(c) * componentSize_;
  if (componentType_ == TINYGLTF_COMPONENT_TYPE_FLOAT) return uint32_t(toFloat(p, componentType_, false));
  uint32_t v = 0;
  std::memcpy(&v, p, componentSize_);  // little-endian hosts only, as tinygltf
  return v;
}

AccessorReader GltfBuffers::reader(int a, const std::string& what, const std::vector<int>& allowed) const {
  if (a < 0 || a >= int(model_.accessors.size())) fail(what + " refers to a missing accessor");
  const tinygltf::Accessor& acc = model_.accessors[size_t(a)];
  if (std::find(allowed.begin(), allowed.end(), acc.componentType) == allowed.end())
    fail(what + " may not be " + typeName(acc.componentType));
  AccessorReader r;
  r.componentType_ = acc.componentType;
  r.components_ = gltfComponentCount(acc.type);
  r.normalized_ = acc.normalized;
  r.componentSize_ = gltfComponentSize(acc.componentType);
  r.count_ = acc.count;
  const size_t element = r.componentSize_ * size_t(std::max(r.components_, 0));
  if (acc.sparse.isSparse || acc.bufferView < 0) {
    r.owned_ = std::make_shared<const std::vector<uint8_t>>(raw(a, what).bytes);
    r.data_ = r.owned_->data();
    r.stride_ = element;
    return r;
  }
  if (element == 0) fail(what + " has an unsupported component type or shape");
  if (acc.count > kMaxDecodedBytes / element) fail(what + " has " + std::to_string(acc.count) + " elements, too many");
  const auto [data, length] = bufferView(acc.bufferView, what);
  const tinygltf::BufferView& bv = model_.bufferViews[size_t(acc.bufferView)];
  const size_t stride = bv.byteStride ? bv.byteStride : element;
  if (stride < element || stride > 252)
    fail(what + ": byte stride " + std::to_string(stride) + " is not between an element and 252");
  const uint64_t span = acc.count == 0 ? 0 : uint64_t{stride} * (acc.count - 1) + element;
  if (acc.byteOffset > length || span > length - acc.byteOffset) fail(what + " reads past the end of its buffer");
  r.data_ = data + acc.byteOffset;
  r.stride_ = stride;
  return r;
}

AccessorReader GltfBuffers::floatReader(int a, const std::string& what, const std::vector<int>& allowed,
                                        const std::vector<int>& components, bool alwaysNormalized) const {
  AccessorReader r = reader(a, what, allowed);
  r.normalized_ = r.normalized_ || alwaysNormalized;
  if (std::find(components.begin(), components.end(), r.components_) == components.end()) {
    fail(what + " has " + std::to_string(r.components_) + " components per element");
  }
  return r;
}

AccessorReader GltfBuffers::integerReader(int a, const std::string& what, const std::vector<int>& allowed) const {
  return reader(a, what, allowed);
}

int GltfBuffers::componentsOf(int a) const { return gltfComponentCount(model_.accessors.at(size_t(a)).type); }

std::vector<float> GltfBuffers::floats(int a, const std::string& what, const std::vector<int>& allowed,
                                       const std::vector<int>& components, bool alwaysNormalized) const {
  const AccessorReader r = floatReader(a, what, allowed, components, alwaysNormalized);
  std::vector<float> out(r.count() * size_t(r.components()));
  for (size_t i = 0; i < r.count(); ++i)
    for (int c = 0; c < r.components(); ++c) out[i * size_t(r.components()) + size_t(c)] = r.component(i, c);
  return out;
}

std::vector<uint32_t> GltfBuffers::integers(int a, const std::string& what, const std::vector<int>& allowed) const {
  const AccessorReader r = integerReader(a, what, allowed);
  std::vector<uint32_t> out(r.count() * size_t(r.components()));
  for (size_t i = 0; i < r.count(); ++i)
    for (int c = 0; c < r.components(); ++c) out[i * size_t(r.components()) + size_t(c)] = r.integer(i, c);
  return out;
}

}  // namespace sb::detail
