// The one checked reader through which every glTF accessor is read (private to src/io).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <tiny_gltf.h>

namespace pa::io::detail {

// An allowed storage of an accessor's components.
struct Encoding {
  int component_type;  // TINYGLTF_COMPONENT_TYPE_*
  bool normalized;
};

// What the caller accepts; `role` names the accessor's use in messages ("WEIGHTS_0 of mesh 0
// primitive 1").
struct AccessorRequest {
  std::string role;
  std::vector<int> types;  // TINYGLTF_TYPE_*
  std::vector<Encoding> encodings;
};

struct AccessorData {
  uint32_t count = 0;
  uint32_t components = 0;
  std::vector<double> values;  // count * components; normalised integers mapped to [0,1]/[-1,1]
};

// Reads accessor `index` of `model` whole: checks index, type, component type, the normalized
// flag, count, byteStride and every bufferView/buffer range (overflow-safe), applies the sparse
// substitution (checked: index range, strictly increasing indices, value ranges), and rejects
// non-finite values. Throws InputError "FILE: accessor 3 (WEIGHTS_0 ...): ..." otherwise.
AccessorData read_accessor(const tinygltf::Model& model, const std::string& file, int index,
                           const AccessorRequest& request);

// "FLOAT", "UNSIGNED_SHORT", ... for messages.
std::string component_type_name(int component_type);

}  // namespace pa::io::detail
