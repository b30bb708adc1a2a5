// Wavefront OBJ as a static scene: v and f lines, polygons kept as polygons.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <string>
#include <string_view>

#include "scene_loaders.hpp"

namespace pa::io::detail {
namespace {

bool is_space(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v';
}

// Splits off the next whitespace-separated token of `line`.
std::string_view next_token(std::string_view& line) {
  size_t start = 0;
  while (start < line.size() && is_space(line[start]))
    ++start;
  size_t end = start;
  while (end < line.size() && !is_space(line[end]))
    ++end;
  const std::string_view token = line.substr(start, end - start);
  line.remove_prefix(end);
  return token;
}

// 'token', built by appending (GCC 12 warns falsely with -Wrestrict on "'" + std::string).
std::string quoted(std::string_view token) {
  std::string text(1, '\'');
  text.append(token);
  text += '\'';
  return text;
}

}  // namespace

Scene load_obj(const std::filesystem::path& path) {
  const std::string file = path.string();
  const std::string text = read_file(path);
  Scene scene;
  scene.source = file;
  std::vector<uint64_t>
      polygon_lines;  // the line of each polygon, for index errors found at the end

  size_t line_number = 0;
  size_t position = 0;
  auto fail = [&](const std::string& what) {
    throw InputError(file + ":" + std::to_string(line_number) + ": " + what);
  };
  while (position < text.size()) {
    const size_t end = std::min(text.find('\n', position), text.size());
    std::string_view line(text.data() + position, end - position);
    position = end + 1;
    ++line_number;
    if (line.find('\0') != std::string_view::npos)
      fail("binary data (a NUL byte): not an OBJ text file");
    if (const size_t comment = line.find('#'); comment != std::string_view::npos)
      line = line.substr(0, comment);

    const std::string_view keyword = next_token(line);
    if (keyword == "v") {
      float xyz[3];
      for (float& value : xyz) {
        const std::string_view token = next_token(line);
        if (token.empty())
          fail("a vertex needs x y z");
        const auto [stop, error] =
            std::from_chars(token.data(), token.data() + token.size(), value);
        if (error != std::errc() || stop != token.data() + token.size())
          fail(quoted(token) + " is not a number");
        if (!std::isfinite(value))
          fail("vertex coordinate " + quoted(token) + " is not finite");
      }
      // Anything after x y z (w, or colours some exporters add) is ignored.
      scene.rest_positions.emplace_back(xyz[0], xyz[1], xyz[2]);
      if (scene.rest_positions.size() >= (uint64_t{1} << 31))
        fail("too many vertices");
    } else if (keyword == "f") {
      uint32_t corners = 0;
      for (std::string_view token = next_token(line); !token.empty(); token = next_token(line)) {
        // v, v/vt, v//vn or v/vt/vn: only the vertex index matters.
        const std::string_view vertex = token.substr(0, token.find('/'));
        int64_t index = 0;
        const auto [stop, error] =
            std::from_chars(vertex.data(), vertex.data() + vertex.size(), index);
        if (vertex.empty() || error != std::errc() || stop != vertex.data() + vertex.size())
          fail(quoted(token) + " is not a face corner (v, v/vt, v//vn or v/vt/vn)");
        const int64_t defined = static_cast<int64_t>(scene.rest_positions.size());
        if (index == 0)
          fail("vertex index 0 (OBJ indices start at 1)");
        if (index < 0) {
          // Relative to the vertices defined so far: -1 is the last one.
          if (-index > defined)
            fail("relative vertex index " + std::to_string(index) + " but only " +
                 std::to_string(defined) + " vertices are defined so far");
          index = defined + index + 1;
        }
        if (index > (int64_t{1} << 31))
          fail("vertex index " + std::to_string(index) + " is too large");
        scene.polygon_indices.push_back(static_cast<uint32_t>(index - 1));
        ++corners;
      }
      if (corners < 3)
        fail("a face needs at least 3 vertices, this one has " + std::to_string(corners));
      scene.polygon_sizes.push_back(corners);
      polygon_lines.push_back(line_number);
      scene.triangle_count += corners - 2;
    }
    // Every other statement (vt, vn, o, g, s, usemtl, mtllib, l, p, ...) carries nothing we use.
  }

  scene.vertex_count = static_cast<uint32_t>(scene.rest_positions.size());
  if (scene.vertex_count == 0)
    throw InputError(file + ": no vertices ('v' lines)");
  if (scene.polygon_sizes.empty())
    throw InputError(file + ": no faces ('f' lines)");
  // Positive indices may point forward, so they are checked once every vertex is known.
  size_t corner = 0;
  for (size_t p = 0; p < scene.polygon_sizes.size(); ++p)
    for (uint32_t c = 0; c < scene.polygon_sizes[p]; ++c, ++corner)
      if (scene.polygon_indices[corner] >= scene.vertex_count)
        throw InputError(file + ":" + std::to_string(polygon_lines[p]) + ": vertex index " +
                         std::to_string(uint64_t{scene.polygon_indices[corner]} + 1) +
                         " but the file has " + std::to_string(scene.vertex_count) + " vertices");
  return scene;
}

}  // namespace pa::io::detail
