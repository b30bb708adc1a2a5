// Checked, sparse-aware reading of glTF accessors into doubles.
#include "gltf_accessor.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>

#include <pointanim/io.hpp>

namespace pa::io::detail {
namespace {

// Scenes stay far below this; it keeps every count and index in 32 bits.
constexpr uint64_t max_accessor_count = uint64_t{1} << 31;

uint32_t component_size(int component_type) {
  switch (component_type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
      return 2;
    case TINYGLTF_COMPONENT_TYPE_INT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT:
      return 4;
    case TINYGLTF_COMPONENT_TYPE_DOUBLE:
      return 8;
    default:
      return 0;
  }
}

uint32_t type_components(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR:
      return 1;
    case TINYGLTF_TYPE_VEC2:
      return 2;
    case TINYGLTF_TYPE_VEC3:
      return 3;
    case TINYGLTF_TYPE_VEC4:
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

std::string type_name(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR:
      return "SCALAR";
    case TINYGLTF_TYPE_VEC2:
      return "VEC2";
    case TINYGLTF_TYPE_VEC3:
      return "VEC3";
    case TINYGLTF_TYPE_VEC4:
      return "VEC4";
    case TINYGLTF_TYPE_MAT2:
      return "MAT2";
    case TINYGLTF_TYPE_MAT3:
      return "MAT3";
    case TINYGLTF_TYPE_MAT4:
      return "MAT4";
    default:
      return "type " + std::to_string(type);
  }
}

std::string encoding_name(const Encoding& encoding) {
  return (encoding.normalized ? "normalized " : "") + component_type_name(encoding.component_type);
}

// Little-endian load, correct on any host.
template <typename Unsigned>
Unsigned load_le(const unsigned char* p) {
  Unsigned value = 0;
  for (size_t i = 0; i < sizeof(Unsigned); ++i)
    value |= static_cast<Unsigned>(Unsigned{p[i]} << (8 * i));
  return value;
}

double load_component(const unsigned char* p, int component_type, bool normalized) {
  switch (component_type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
      const auto v = static_cast<int8_t>(p[0]);
      return normalized ? std::max(v / 127.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return normalized ? p[0] / 255.0 : p[0];
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
      const auto v = static_cast<int16_t>(load_le<uint16_t>(p));
      return normalized ? std::max(v / 32767.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      const uint16_t v = load_le<uint16_t>(p);
      return normalized ? v / 65535.0 : v;
    }
    case TINYGLTF_COMPONENT_TYPE_INT:
      return static_cast<int32_t>(load_le<uint32_t>(p));
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
      return load_le<uint32_t>(p);
    case TINYGLTF_COMPONENT_TYPE_FLOAT:
      return std::bit_cast<float>(load_le<uint32_t>(p));
    case TINYGLTF_COMPONENT_TYPE_DOUBLE:
      return std::bit_cast<double>(load_le<uint64_t>(p));
    default:
      return 0.0;
  }
}

class AccessorReader {
 public:
  AccessorReader(const tinygltf::Model& model, const std::string& file, int index,
                 const AccessorRequest& request)
      : model_(model),
        request_(request),
        prefix_(file + ": accessor " + std::to_string(index) + " (" + request.role + "): ") {
    if (index < 0 || static_cast<size_t>(index) >= model.accessors.size())
      throw InputError(file + ": " + request.role + " refers to accessor " + std::to_string(index) +
                       " but the file has " + std::to_string(model.accessors.size()) +
                       " accessors");
    accessor_ = &model.accessors[static_cast<size_t>(index)];
  }

  AccessorData read() {
    const tinygltf::Accessor& a = *accessor_;
    check_type_and_encoding();
    if (a.count == 0)
      fail("count is 0 (glTF requires at least 1)");
    if (a.count > max_accessor_count)
      fail("count " + std::to_string(a.count) + " is too large");

    AccessorData data;
    data.count = static_cast<uint32_t>(a.count);
    data.components = type_components(a.type);
    // The view must hold the elements before they are allocated: a count of 2^31 over a view of
    // a few bytes is refused, not given 48 GiB first.
    const uint64_t stride = a.bufferView >= 0 ? dense_stride(data) : 0;
    data.values.assign(static_cast<size_t>(data.count) * data.components, 0.0);

    if (a.bufferView >= 0)
      read_dense(data, stride);
    if (a.sparse.isSparse)
      apply_sparse(data);

    for (size_t i = 0; i < data.values.size(); ++i)
      if (!std::isfinite(data.values[i]))
        fail("element " + std::to_string(i / data.components) + " component " +
             std::to_string(i % data.components) + " is not finite");
    return data;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const { throw InputError(prefix_ + what); }

  void check_type_and_encoding() const {
    const tinygltf::Accessor& a = *accessor_;
    if (std::find(request_.types.begin(), request_.types.end(), a.type) == request_.types.end()) {
      std::string expected;
      for (const int t : request_.types)
        expected += (expected.empty() ? "" : " or ") + type_name(t);
      fail("type " + type_name(a.type) + " where " + expected + " is required");
    }
    if (component_size(a.componentType) == 0)
      fail("invalid componentType " + std::to_string(a.componentType));
    const Encoding actual{a.componentType, a.normalized};
    const bool allowed =
        std::any_of(request_.encodings.begin(), request_.encodings.end(), [&](const Encoding& e) {
          return e.component_type == actual.component_type && e.normalized == actual.normalized;
        });
    if (!allowed) {
      std::string expected;
      for (const Encoding& e : request_.encodings)
        expected += (expected.empty() ? "" : ", ") + encoding_name(e);
      fail("component type " + encoding_name(actual) + " is not allowed here (expected " +
           expected + ")");
    }
  }

  // The bytes of bufferView `view_index`, range-checked against its buffer.
  std::span<const unsigned char> view_bytes(int view_index, const std::string& what) const {
    if (view_index < 0 || static_cast<size_t>(view_index) >= model_.bufferViews.size())
      fail(what + " refers to bufferView " + std::to_string(view_index) + " but the file has " +
           std::to_string(model_.bufferViews.size()));
    const tinygltf::BufferView& view = model_.bufferViews[static_cast<size_t>(view_index)];
    if (view.buffer < 0 || static_cast<size_t>(view.buffer) >= model_.buffers.size())
      fail("bufferView " + std::to_string(view_index) + " refers to buffer " +
           std::to_string(view.buffer) + " but the file has " +
           std::to_string(model_.buffers.size()));
    const std::vector<unsigned char>& buffer =
        model_.buffers[static_cast<size_t>(view.buffer)].data;
    const uint64_t begin = view.byteOffset;
    const uint64_t length = view.byteLength;
    if (begin > buffer.size() || length > buffer.size() - begin)
      fail("bufferView " + std::to_string(view_index) + " range " + std::to_string(begin) + ".." +
           std::to_string(begin + length) + " exceeds buffer " + std::to_string(view.buffer) +
           " of " + std::to_string(buffer.size()) + " bytes");
    return {buffer.data() + begin, static_cast<size_t>(length)};
  }

  // Checks that `count` elements of `element_size` bytes, `stride` apart from `offset`, lie
  // inside `bytes` (no overflow: every factor is bounded before multiplying in 64 bits).
  void check_range(std::span<const unsigned char> bytes, uint64_t offset, uint64_t count,
                   uint64_t stride, uint64_t element_size, const std::string& what) const {
    const uint64_t last = (count - 1) * stride;  // count < 2^31, stride < 2^32: fits
    const uint64_t end = offset + last + element_size;
    if (offset > bytes.size() || end > bytes.size() || end < offset)
      fail(what + " needs bytes " + std::to_string(offset) + ".." + std::to_string(end) +
           " but its bufferView has " + std::to_string(bytes.size()) + " bytes");
  }

  // The element stride of the accessor's view, after checking that the view holds every element
  // (data.count and data.components set, values not yet allocated).
  uint64_t dense_stride(const AccessorData& data) const {
    const tinygltf::Accessor& a = *accessor_;
    const std::span<const unsigned char> bytes = view_bytes(a.bufferView, "the accessor");
    const tinygltf::BufferView& view = model_.bufferViews[static_cast<size_t>(a.bufferView)];
    const uint64_t size = component_size(a.componentType);
    const uint64_t element = size * data.components;
    uint64_t stride = element;
    if (view.byteStride != 0) {
      if (view.byteStride < element || view.byteStride % size != 0 || view.byteStride > 0xFFFFFFFFu)
        fail("byteStride " + std::to_string(view.byteStride) + " of bufferView " +
             std::to_string(a.bufferView) + " does not fit elements of " + std::to_string(element) +
             " bytes");
      stride = view.byteStride;
    }
    check_range(bytes, a.byteOffset, data.count, stride, element, "the accessor");
    return stride;
  }

  void read_dense(AccessorData& data, uint64_t stride) const {
    const tinygltf::Accessor& a = *accessor_;
    const std::span<const unsigned char> bytes = view_bytes(a.bufferView, "the accessor");
    const uint64_t size = component_size(a.componentType);
    for (uint64_t i = 0; i < data.count; ++i) {
      const unsigned char* p = bytes.data() + a.byteOffset + i * stride;
      for (uint32_t c = 0; c < data.components; ++c)
        data.values[i * data.components + c] =
            load_component(p + c * size, a.componentType, a.normalized);
    }
  }

  void apply_sparse(AccessorData& data) const {
    const tinygltf::Accessor& a = *accessor_;
    const auto& sparse = a.sparse;
    if (sparse.count < 1 || static_cast<uint64_t>(sparse.count) > data.count)
      fail("sparse count " + std::to_string(sparse.count) + " is outside 1.." +
           std::to_string(data.count));
    const int index_type = sparse.indices.componentType;
    if (index_type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
        index_type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
        index_type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
      fail("sparse indices have component type " + component_type_name(index_type) +
           " (expected UNSIGNED_BYTE, UNSIGNED_SHORT or UNSIGNED_INT)");
    if (sparse.indices.byteOffset < 0 || sparse.values.byteOffset < 0)
      fail("sparse byteOffset is negative");
    const uint64_t count = static_cast<uint64_t>(sparse.count);
    const uint64_t index_size = component_size(index_type);
    const uint64_t value_size = component_size(a.componentType);
    const uint64_t element = value_size * data.components;

    const auto index_bytes = view_bytes(sparse.indices.bufferView, "sparse indices");
    check_range(index_bytes, static_cast<uint64_t>(sparse.indices.byteOffset), count, index_size,
                index_size, "sparse indices");
    const auto value_bytes = view_bytes(sparse.values.bufferView, "sparse values");
    check_range(value_bytes, static_cast<uint64_t>(sparse.values.byteOffset), count, element,
                element, "sparse values");

    int64_t previous = -1;
    for (uint64_t i = 0; i < count; ++i) {
      const auto target = static_cast<int64_t>(load_component(
          index_bytes.data() + static_cast<uint64_t>(sparse.indices.byteOffset) + i * index_size,
          index_type, false));
      if (target >= static_cast<int64_t>(data.count))
        fail("sparse index " + std::to_string(i) + " is " + std::to_string(target) +
             ", past the accessor's count " + std::to_string(data.count));
      if (target <= previous)
        fail("sparse indices are not strictly increasing (index " + std::to_string(i) + " is " +
             std::to_string(target) + " after " + std::to_string(previous) + ")");
      previous = target;
      const unsigned char* p =
          value_bytes.data() + static_cast<uint64_t>(sparse.values.byteOffset) + i * element;
      for (uint32_t c = 0; c < data.components; ++c)
        data.values[static_cast<uint64_t>(target) * data.components + c] =
            load_component(p + c * value_size, a.componentType, a.normalized);
    }
  }

  const tinygltf::Model& model_;
  const AccessorRequest& request_;
  std::string prefix_;
  const tinygltf::Accessor* accessor_ = nullptr;
};

}  // namespace

std::string component_type_name(int component_type) {
  switch (component_type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
      return "BYTE";
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return "UNSIGNED_BYTE";
    case TINYGLTF_COMPONENT_TYPE_SHORT:
      return "SHORT";
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
      return "UNSIGNED_SHORT";
    case TINYGLTF_COMPONENT_TYPE_INT:
      return "INT";
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
      return "UNSIGNED_INT";
    case TINYGLTF_COMPONENT_TYPE_FLOAT:
      return "FLOAT";
    case TINYGLTF_COMPONENT_TYPE_DOUBLE:
      return "DOUBLE";
    default:
      return "componentType " + std::to_string(component_type);
  }
}

AccessorData read_accessor(const tinygltf::Model& model, const std::string& file, int index,
                           const AccessorRequest& request) {
  return AccessorReader(model, file, index, request).read();
}

}  // namespace pa::io::detail
