// Stanford PLY as a static scene: ASCII, binary little- and big-endian; the vertex element's
// x, y, z and the face element's vertex_indices (or vertex_index) list; other elements and
// properties are read past. Every count is checked against the bytes the file really has before
// anything is allocated.
#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "scene_loaders.hpp"

namespace pa::io::detail {
namespace {

enum class Format { ascii, little_endian, big_endian };
enum class Type : uint8_t { int8, uint8, int16, uint16, int32, uint32, float32, float64 };

std::optional<Type> parse_type(std::string_view name) {
  if (name == "char" || name == "int8")
    return Type::int8;
  if (name == "uchar" || name == "uint8")
    return Type::uint8;
  if (name == "short" || name == "int16")
    return Type::int16;
  if (name == "ushort" || name == "uint16")
    return Type::uint16;
  if (name == "int" || name == "int32")
    return Type::int32;
  if (name == "uint" || name == "uint32")
    return Type::uint32;
  if (name == "float" || name == "float32")
    return Type::float32;
  if (name == "double" || name == "float64")
    return Type::float64;
  return std::nullopt;
}

size_t size_of(Type type) {
  switch (type) {
    case Type::int8:
    case Type::uint8:
      return 1;
    case Type::int16:
    case Type::uint16:
      return 2;
    case Type::int32:
    case Type::uint32:
    case Type::float32:
      return 4;
    case Type::float64:
      return 8;
  }
  return 1;
}

bool is_integer(Type type) {
  return type != Type::float32 && type != Type::float64;
}

struct Property {
  std::string name;
  Type type = Type::float32;
  bool is_list = false;
  Type count_type = Type::uint8;  // lists only
};

struct Element {
  std::string name;
  uint64_t count = 0;
  std::vector<Property> properties;
};

// A PLY vertex or face count beyond this is refused (the scene's vertex indices are 32-bit).
constexpr uint64_t max_count = uint64_t{1} << 31;

std::string_view next_token(std::string_view& line) {
  size_t start = line.find_first_not_of(" \t\r");
  if (start == std::string_view::npos) {
    line = {};
    return {};
  }
  size_t end = line.find_first_of(" \t\r", start);
  if (end == std::string_view::npos)
    end = line.size();
  const std::string_view token = line.substr(start, end - start);
  line.remove_prefix(end);
  return token;
}

class PlyReader {
 public:
  PlyReader(std::string file, std::string text) : file_(std::move(file)), text_(std::move(text)) {}

  Scene read() {
    read_header();
    Scene scene;
    scene.source = file_;
    for (const Element& element : elements_) {
      if (&element == vertex_element_)
        read_vertices(element, scene);
      else if (&element == face_element_)
        read_faces(element, scene);
      else
        skip_element(element);
    }
    scene.vertex_count = static_cast<uint32_t>(scene.rest_positions.size());
    if (scene.vertex_count == 0)
      throw InputError(file_ + ": no vertices (element vertex is empty)");
    if (scene.polygon_sizes.empty())
      throw InputError(file_ + ": no faces (element face is missing or empty)");
    return scene;
  }

 private:
  [[noreturn]] void header_fail(const std::string& what) const {
    throw InputError(file_ + ":" + std::to_string(line_) + ": " + what);
  }
  [[noreturn]] void data_fail(const std::string& what) const {
    if (format_ == Format::ascii)
      throw InputError(file_ + ":" + std::to_string(line_) + ": " + what);
    throw InputError(file_ + ": byte " + std::to_string(position_) + ": " + what);
  }

  // The next header line, without its line break.
  std::string_view header_line() {
    if (position_ >= text_.size())
      header_fail("the header has no end_header line");
    const size_t end = std::min(text_.find('\n', position_), text_.size());
    std::string_view line(text_.data() + position_, end - position_);
    position_ = std::min(end + 1, text_.size());
    ++line_;
    if (!line.empty() && line.back() == '\r')
      line.remove_suffix(1);
    return line;
  }

  void read_header() {
    if (text_.compare(0, 3, "ply") != 0 ||
        (text_.size() > 3 && text_[3] != '\n' && text_[3] != '\r'))
      throw InputError(file_ + ": not a PLY file (it does not start with the line 'ply')");
    header_line();
    bool have_format = false;
    for (;;) {
      std::string_view line = header_line();
      const std::string_view keyword = next_token(line);
      if (keyword == "end_header")
        break;
      if (keyword.empty() || keyword == "comment" || keyword == "obj_info")
        continue;
      if (keyword == "format") {
        const std::string_view kind = next_token(line);
        const std::string_view version = next_token(line);
        if (kind == "ascii")
          format_ = Format::ascii;
        else if (kind == "binary_little_endian")
          format_ = Format::little_endian;
        else if (kind == "binary_big_endian")
          format_ = Format::big_endian;
        else
          header_fail("unknown format '" + std::string(kind) +
                      "' (ascii, binary_little_endian or binary_big_endian)");
        if (version != "1.0")
          header_fail("unsupported PLY version '" + std::string(version) + "' (1.0)");
        have_format = true;
      } else if (keyword == "element") {
        Element element;
        element.name = std::string(next_token(line));
        const std::string_view count = next_token(line);
        const auto [stop, error] =
            std::from_chars(count.data(), count.data() + count.size(), element.count);
        if (element.name.empty() || count.empty() || error != std::errc() ||
            stop != count.data() + count.size())
          header_fail("expected 'element NAME COUNT' with a count >= 0");
        if (element.count > max_count)
          header_fail("element " + element.name + " has " + std::to_string(element.count) +
                      " entries, more than the 2^31 this reader accepts");
        elements_.push_back(std::move(element));
      } else if (keyword == "property") {
        if (elements_.empty())
          header_fail("a property before any element");
        Property property;
        std::string_view type = next_token(line);
        if (type == "list") {
          property.is_list = true;
          const auto count_type = parse_type(next_token(line));
          if (!count_type || !is_integer(*count_type))
            header_fail("a list's count type must be an integer type");
          property.count_type = *count_type;
          type = next_token(line);
        }
        const auto value_type = parse_type(type);
        if (!value_type)
          header_fail("unknown property type '" + std::string(type) + "'");
        property.type = *value_type;
        property.name = std::string(next_token(line));
        if (property.name.empty())
          header_fail("a property needs a name");
        elements_.back().properties.push_back(std::move(property));
      } else {
        header_fail("unknown header line '" + std::string(keyword) + "'");
      }
    }
    if (!have_format)
      header_fail("the header has no format line");
    ++line_;  // ASCII data starts on the line after end_header

    for (const Element& element : elements_) {
      if (element.name == "vertex" && vertex_element_ == nullptr)
        vertex_element_ = &element;
      if (element.name == "face" && face_element_ == nullptr)
        face_element_ = &element;
    }
    if (vertex_element_ == nullptr)
      header_fail("no vertex element");
    for (const char* axis : {"x", "y", "z"}) {
      const auto& props = vertex_element_->properties;
      const auto it = std::find_if(props.begin(), props.end(),
                                   [&](const Property& p) { return p.name == axis; });
      if (it == props.end() || it->is_list)
        header_fail(std::string("the vertex element has no scalar property ") + axis);
    }
    if (face_element_ != nullptr) {
      const auto& props = face_element_->properties;
      const auto it = std::find_if(props.begin(), props.end(), [](const Property& p) {
        return p.name == "vertex_indices" || p.name == "vertex_index";
      });
      if (it == props.end() || !it->is_list || !is_integer(it->type))
        header_fail("the face element has no integer list property vertex_indices");
    }
    check_size_up_front();
  }

  // Resource limit: every element needs at least this many bytes per entry (binary: the scalar
  // sizes plus each list's count; ASCII: one digit and one separator per value), so a header
  // that announces more entries than the file can hold is refused before any allocation.
  void check_size_up_front() const {
    const uint64_t remaining = text_.size() - position_;
    uint64_t needed = 0;
    for (const Element& element : elements_) {
      uint64_t per_entry = 0;
      for (const Property& p : element.properties)
        per_entry += format_ == Format::ascii ? 2 : size_of(p.is_list ? p.count_type : p.type);
      needed += per_entry * element.count;
    }
    if (needed > remaining)
      throw InputError(file_ + ": the header announces data of at least " + std::to_string(needed) +
                       " bytes, but only " + std::to_string(remaining) +
                       " follow it (truncated file or wrong counts)");
  }

  // One value as double (integers exactly: they are at most 32-bit).
  double value(Type type) {
    if (format_ == Format::ascii)
      return ascii_value(type);
    const size_t size = size_of(type);
    if (text_.size() - position_ < size)
      data_fail("the file ends inside element data");
    unsigned char bytes[8];
    std::memcpy(bytes, text_.data() + position_, size);
    const bool swap = (format_ == Format::big_endian) != (std::endian::native == std::endian::big);
    if (swap)
      std::reverse(bytes, bytes + size);
    position_ += size;
    switch (type) {
      case Type::int8:
        return static_cast<int8_t>(bytes[0]);
      case Type::uint8:
        return bytes[0];
      case Type::int16: {
        int16_t v;
        std::memcpy(&v, bytes, 2);
        return v;
      }
      case Type::uint16: {
        uint16_t v;
        std::memcpy(&v, bytes, 2);
        return v;
      }
      case Type::int32: {
        int32_t v;
        std::memcpy(&v, bytes, 4);
        return v;
      }
      case Type::uint32: {
        uint32_t v;
        std::memcpy(&v, bytes, 4);
        return v;
      }
      case Type::float32: {
        float v;
        std::memcpy(&v, bytes, 4);
        return v;
      }
      case Type::float64: {
        double v;
        std::memcpy(&v, bytes, 8);
        return v;
      }
    }
    return 0.0;
  }

  // ASCII data: values separated by blanks, entries by line breaks (not enforced: a value may
  // follow on the next line, as some writers wrap long lists).
  double ascii_value(Type type) {
    while (position_ < text_.size() && (text_[position_] == ' ' || text_[position_] == '\t' ||
                                        text_[position_] == '\r' || text_[position_] == '\n')) {
      if (text_[position_] == '\n')
        ++line_;
      ++position_;
    }
    const size_t start = position_;
    while (position_ < text_.size() && text_[position_] != ' ' && text_[position_] != '\t' &&
           text_[position_] != '\r' && text_[position_] != '\n')
      ++position_;
    const std::string_view token(text_.data() + start, position_ - start);
    if (token.empty())
      data_fail("the file ends inside element data");
    double v = 0.0;
    const auto [stop, error] = std::from_chars(token.data(), token.data() + token.size(), v);
    if (error != std::errc() || stop != token.data() + token.size())
      data_fail("'" + std::string(token) + "' is not a number");
    if (is_integer(type) && (v != std::floor(v) || std::fabs(v) > 4294967295.0))
      data_fail("'" + std::string(token) + "' is not an integer of the property's type");
    return v;
  }

  uint64_t list_count(const Property& p) {
    const double count = value(p.count_type);
    if (!(count >= 0.0))
      data_fail("negative list length " + std::to_string(static_cast<int64_t>(count)));
    return static_cast<uint64_t>(count);
  }

  void skip_element(const Element& element) {
    for (uint64_t i = 0; i < element.count; ++i)
      for (const Property& p : element.properties) {
        const uint64_t n = p.is_list ? list_count(p) : 1;
        if (format_ != Format::ascii) {
          if (n * size_of(p.type) > text_.size() - position_)
            data_fail("element " + element.name + " " + std::to_string(i) +
                      ": a list runs past the end of the file");
          position_ += n * size_of(p.type);
        } else {
          for (uint64_t k = 0; k < n; ++k)
            value(p.type);
        }
      }
  }

  void read_vertices(const Element& element, Scene& scene) {
    scene.rest_positions.reserve(element.count);
    for (uint64_t i = 0; i < element.count; ++i) {
      double xyz[3] = {0.0, 0.0, 0.0};
      for (const Property& p : element.properties) {
        if (p.is_list) {
          const uint64_t n = list_count(p);
          for (uint64_t k = 0; k < n; ++k)
            value(p.type);
          continue;
        }
        const double v = value(p.type);
        const int axis = p.name == "x" ? 0 : p.name == "y" ? 1 : p.name == "z" ? 2 : -1;
        if (axis >= 0) {
          if (!std::isfinite(static_cast<float>(v)))
            data_fail("vertex " + std::to_string(i) + ": coordinate " + p.name +
                      " is not a finite float");
          xyz[axis] = v;
        }
      }
      scene.rest_positions.emplace_back(static_cast<float>(xyz[0]), static_cast<float>(xyz[1]),
                                        static_cast<float>(xyz[2]));
    }
  }

  void read_faces(const Element& element, Scene& scene) {
    const uint64_t vertex_count = vertex_element_->count;
    scene.polygon_sizes.reserve(element.count);
    for (uint64_t i = 0; i < element.count; ++i) {
      for (const Property& p : element.properties) {
        const bool corners = p.name == "vertex_indices" || p.name == "vertex_index";
        if (!p.is_list) {
          value(p.type);
          continue;
        }
        const uint64_t n = list_count(p);
        if (!corners) {
          for (uint64_t k = 0; k < n; ++k)
            value(p.type);
          continue;
        }
        if (n < 3)
          data_fail("face " + std::to_string(i) + " has " + std::to_string(n) +
                    " corners, a face needs at least 3");
        if (n * (format_ == Format::ascii ? 2 : size_of(p.type)) > text_.size() - position_)
          data_fail("face " + std::to_string(i) + ": " + std::to_string(n) +
                    " corners run past the end of the file");
        for (uint64_t k = 0; k < n; ++k) {
          const double index = value(p.type);
          if (!(index >= 0.0 && index < static_cast<double>(vertex_count)))
            data_fail("face " + std::to_string(i) + ": vertex index " +
                      std::to_string(static_cast<int64_t>(index)) + " but the file has " +
                      std::to_string(vertex_count) + " vertices");
          scene.polygon_indices.push_back(static_cast<uint32_t>(index));
        }
        if (scene.polygon_indices.size() > max_count)
          data_fail("more than 2^31 face corners");
        scene.polygon_sizes.push_back(static_cast<uint32_t>(n));
        scene.triangle_count += static_cast<uint32_t>(n - 2);
      }
    }
  }

  std::string file_;
  std::string text_;
  size_t position_ = 0;
  size_t line_ = 0;
  Format format_ = Format::ascii;
  std::vector<Element> elements_;
  const Element* vertex_element_ = nullptr;
  const Element* face_element_ = nullptr;
};

}  // namespace

Scene load_ply(const std::filesystem::path& path) {
  return PlyReader(path.string(), read_file(path)).read();
}

}  // namespace pa::io::detail
