// Test helper: builds small glTF 2.0 files by hand (nlohmann JSON + a base64 data-URI buffer, or a
// .glb), so that tests know every byte and transform of the scenes they load.
#pragma once

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace pa::io::test {

using nlohmann::json;

inline std::string base64(const std::vector<unsigned char>& bytes) {
  static const char alphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (size_t i = 0; i < bytes.size(); i += 3) {
    const uint32_t chunk = (uint32_t{bytes[i]} << 16) |
                           (i + 1 < bytes.size() ? uint32_t{bytes[i + 1]} << 8 : 0u) |
                           (i + 2 < bytes.size() ? uint32_t{bytes[i + 2]} : 0u);
    out += alphabet[(chunk >> 18) & 63];
    out += alphabet[(chunk >> 12) & 63];
    out += i + 1 < bytes.size() ? alphabet[(chunk >> 6) & 63] : '=';
    out += i + 2 < bytes.size() ? alphabet[chunk & 63] : '=';
  }
  return out;
}

constexpr int kByte = 5120, kUnsignedByte = 5121, kShort = 5122, kUnsignedShort = 5123,
              kUnsignedInt = 5125, kFloat = 5126;

class GltfBuilder {
 public:
  GltfBuilder() {
    doc["asset"] = {{"version", "2.0"}, {"generator", "pointanim io tests"}};
    doc["scene"] = 0;
    doc["scenes"] = json::array({json::object({{"nodes", json::array()}})});
    doc["nodes"] = json::array();
    doc["meshes"] = json::array();
    doc["accessors"] = json::array();
    doc["bufferViews"] = json::array();
  }

  // Appends raw bytes as a bufferView (4-byte aligned) and returns its index.
  int add_view(const void* data, size_t size, int stride = 0) {
    while (bin.size() % 4 != 0)
      bin.push_back(0);
    json view = {{"buffer", 0}, {"byteOffset", bin.size()}, {"byteLength", size}};
    if (stride)
      view["byteStride"] = stride;
    const auto* bytes = static_cast<const unsigned char*>(data);
    bin.insert(bin.end(), bytes, bytes + size);
    doc["bufferViews"].push_back(view);
    return static_cast<int>(doc["bufferViews"].size() - 1);
  }

  // An accessor over a fresh bufferView holding `values` (element type T, e.g. float, uint8_t).
  template <typename T>
  int add_accessor(const std::vector<T>& values, int component_type, const std::string& type,
                   size_t count, bool normalized = false) {
    const int view = add_view(values.data(), values.size() * sizeof(T));
    json accessor = {
        {"bufferView", view}, {"componentType", component_type}, {"count", count}, {"type", type}};
    if (normalized)
      accessor["normalized"] = true;
    doc["accessors"].push_back(accessor);
    return static_cast<int>(doc["accessors"].size() - 1);
  }
  int add_floats(const std::vector<float>& values, const std::string& type, size_t components) {
    return add_accessor(values, kFloat, type, values.size() / components);
  }

  int add_node(json node) {
    doc["nodes"].push_back(std::move(node));
    return static_cast<int>(doc["nodes"].size() - 1);
  }
  void add_root(int node) { doc["scenes"][0]["nodes"].push_back(node); }

  int add_mesh(json primitives) {
    doc["meshes"].push_back({{"primitives", std::move(primitives)}});
    return static_cast<int>(doc["meshes"].size() - 1);
  }

  json finished() const {
    json out = doc;
    out["buffers"] =
        json::array({{{"byteLength", bin.size()},
                      {"uri", "data:application/octet-stream;base64," + base64(bin)}}});
    return out;
  }

  void write_gltf(const std::filesystem::path& path) const {
    std::ofstream(path, std::ios::binary) << finished().dump();
  }

  std::vector<char> glb_bytes() const {
    json out = doc;
    out["buffers"] = json::array({{{"byteLength", bin.size()}}});
    std::string text = out.dump();
    while (text.size() % 4 != 0)
      text += ' ';
    std::vector<unsigned char> payload = bin;
    while (payload.size() % 4 != 0)
      payload.push_back(0);
    // Assembled in a std::string: GCC 12 warns falsely (-Wstringop-overflow) on vector inserts.
    std::string glb("glTF");
    auto put = [&](uint32_t v) {
      for (int i = 0; i < 4; ++i)
        glb += static_cast<char>((v >> (8 * i)) & 0xFF);
    };
    put(2);
    put(static_cast<uint32_t>(12 + 8 + text.size() + 8 + payload.size()));
    put(static_cast<uint32_t>(text.size()));
    put(0x4E4F534A);
    glb += text;
    put(static_cast<uint32_t>(payload.size()));
    put(0x004E4942);
    glb.append(reinterpret_cast<const char*>(payload.data()), payload.size());
    return {glb.begin(), glb.end()};
  }

  void write_glb(const std::filesystem::path& path) const {
    const std::vector<char> bytes = glb_bytes();
    std::ofstream(path, std::ios::binary)
        .write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  }

  json doc;
  std::vector<unsigned char> bin;
};

// A per-test scratch folder under the build tree, emptied at creation.
inline std::filesystem::path scratch_dir(const std::string& name) {
  const std::filesystem::path dir =
      std::filesystem::path(PA_BINARY_DIR) / "test_scratch" / "io" / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

inline void write_text(const std::filesystem::path& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

}  // namespace pa::io::test
