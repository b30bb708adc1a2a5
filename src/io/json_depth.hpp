// Guards run before a JSON parser sees a document (private to src/io).
#pragma once

#include <cstddef>
#include <string_view>

namespace pa::io::detail {

// The deepest nesting of arrays/objects in `text`, scanning at most until it exceeds `limit`
// (then returns limit + 1). Brackets inside strings do not count. Used to refuse documents a
// recursive consumer (tinygltf's extras, our own walkers) could not handle.
std::size_t json_nesting_depth(std::string_view text, std::size_t limit);

}  // namespace pa::io::detail
