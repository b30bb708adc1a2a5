// PLY loading: ASCII and both binary byte orders, polygons kept, other elements and properties
// read past, and every kind of bad input refused with the file and the line or byte offset.
#include <algorithm>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <pointanim/io.hpp>

#include "gltf_builder.hpp"
#include "quad_and_triangle.hpp"

namespace pa::io {
namespace {

std::filesystem::path write_ply(const std::string& name, const std::string& bytes) {
  const auto path = test::scratch_dir("ply_" + name) / (name + ".ply");
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  return path;
}

template <class T>
std::string raw(T value, bool big_endian) {
  std::string bytes(sizeof(T), '\0');
  std::memcpy(bytes.data(), &value, sizeof(T));
  if (big_endian)
    std::reverse(bytes.begin(), bytes.end());
  return bytes;
}

const std::string ascii_quad_and_triangle =
    "ply\n"
    "format ascii 1.0\n"
    "comment a quad and a triangle\n"
    "obj_info made by hand\n"
    "element vertex 5\n"
    "property float x\n"
    "property float y\n"
    "property float z\n"
    "property uchar red\n"
    "element face 2\n"
    "property list uchar int vertex_indices\n"
    "property int flags\n"
    "element edge 1\n"
    "property int vertex1\n"
    "property int vertex2\n"
    "end_header\n"
    "0 0 0 255\n"
    "1 0 0 0\n"
    "1 1 0 0\n"
    "0 1 0 0\n"
    "2 0.5 -1.5e-1 7\n"
    "4 0 1 2 3 9\n"
    "3 1 4 2 0\n"
    "0 1\n";

TEST(PlyScene, ReadsAsciiPolygonsAndSkipsOtherData) {
  const auto path = write_ply("ascii", ascii_quad_and_triangle);
  const Scene scene = load_scene(path);
  test::expect_quad_and_triangle(scene, path);
}

// The same square in both byte orders, doubles and uint32 corners, with a list property on the
// vertices (read past).
std::string binary_square(bool big_endian) {
  std::string text = std::string("ply\r\nformat ") +
                     (big_endian ? "binary_big_endian" : "binary_little_endian") +
                     " 1.0\r\n"
                     "element vertex 4\r\n"
                     "property double x\r\n"
                     "property list uint8 int16 extra\r\n"
                     "property double y\r\n"
                     "property double z\r\n"
                     "element face 2\r\n"
                     "property list uchar uint vertex_index\r\n"
                     "end_header\r\n";
  const double xyz[4][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0.25}, {0, 1, 0}};
  for (const auto& p : xyz) {
    text += raw(p[0], big_endian) + raw(uint8_t{2}, big_endian) + raw(int16_t{-3}, big_endian) +
            raw(int16_t{5}, big_endian) + raw(p[1], big_endian) + raw(p[2], big_endian);
  }
  const std::vector<std::vector<uint32_t>> faces = {{0, 1, 2}, {0, 2, 3}};
  for (const std::vector<uint32_t>& tri : faces) {
    text += raw(uint8_t{3}, big_endian);
    for (uint32_t i : tri)
      text += raw(i, big_endian);
  }
  return text;
}

TEST(PlyScene, ReadsBothBinaryByteOrders) {
  for (bool big_endian : {false, true}) {
    const Scene scene =
        load_scene(write_ply(big_endian ? "big" : "little", binary_square(big_endian)));
    EXPECT_EQ(scene.vertex_count, 4u);
    EXPECT_EQ(scene.rest_positions[2], Vec3(1.0f, 1.0f, 0.25f));
    EXPECT_EQ(scene.polygon_indices, (std::vector<uint32_t>{0, 1, 2, 0, 2, 3}));
    EXPECT_EQ(scene.triangle_count, 2u);
  }
}

void expect_refused(const std::string& name, const std::string& bytes, const std::string& part) {
  const auto path = write_ply(name, bytes);
  try {
    load_scene(path);
    ADD_FAILURE() << name << ": accepted; expected an error containing: " << part;
  } catch (const InputError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find(path.string()), std::string::npos) << message;
    EXPECT_NE(message.find(part), std::string::npos) << name << ": " << message;
  }
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return text.replace(at, from.size(), to);
}

TEST(PlyScene, RefusesBadInputNamingTheLineOrByte) {
  const std::string& ok = ascii_quad_and_triangle;
  expect_refused("not_ply", "solid cube\n", "not a PLY file");
  expect_refused("no_end", "ply\nformat ascii 1.0\nelement vertex 1\n", "no end_header");
  expect_refused("format", replaced(ok, "format ascii 1.0", "format utf8 1.0"),
                 ":2: unknown format");
  expect_refused("version", replaced(ok, "ascii 1.0", "ascii 2.0"), "unsupported PLY version");
  expect_refused("type", replaced(ok, "property uchar red", "property colour red"),
                 ":9: unknown property type 'colour'");
  expect_refused("no_z", replaced(ok, "property float z\n", ""), "no scalar property z");
  expect_refused("huge_count", replaced(ok, "element vertex 5", "element vertex 4000000000"),
                 "more than the 2^31");
  // More entries than the bytes that follow could hold: refused before reading (no allocation).
  expect_refused("short_file", replaced(ok, "element vertex 5", "element vertex 100000"),
                 "only 76 follow it");
  expect_refused("index", replaced(ok, "3 1 4 2 0", "3 1 5 2 0"),
                 ":23: face 1: vertex index 5 but the file has 5 vertices");
  expect_refused("negative", replaced(ok, "3 1 4 2 0", "3 1 -1 2 0"), "vertex index -1");
  expect_refused("two_corners", replaced(ok, "3 1 4 2 0", "2 1 4 0 0"), "face 1 has 2 corners");
  expect_refused("nan", replaced(ok, "2 0.5 -1.5e-1 7", "2 nan 0 7"),
                 ":21: vertex 4: coordinate y is not a finite float");
  expect_refused("float_overflow", replaced(ok, "2 0.5 -1.5e-1 7", "2 1e39 0 7"),
                 "vertex 4: coordinate y is not a finite float");
  expect_refused("text", replaced(ok, "1 1 0 0\n", "1 one 0 0\n"), ":19: 'one' is not a number");
  expect_refused("fraction_index", replaced(ok, "3 1 4 2 0", "3 1 4.5 2 0"), "not an integer");
  expect_refused("no_faces", replaced(ok, "element face 2", "element face 0"), "no faces");

  std::string truncated = binary_square(false);
  truncated.resize(truncated.size() - 3);
  expect_refused("truncated", truncated, ": byte ");
  std::string past = binary_square(true);
  past[past.size() - 1] = 9;  // last corner of the last face: 9 >= 4 vertices
  expect_refused("binary_index", past,
                 "byte " + std::to_string(past.size()) +
                     ": face 1: vertex index 9 but the file has 4 vertices");
}

}  // namespace
}  // namespace pa::io
