// OBJ loading: v/f forms, negative indices, polygons kept, errors naming file:line.
#include <gtest/gtest.h>

#include <pointanim/io.hpp>

#include "gltf_builder.hpp"
#include "quad_and_triangle.hpp"

namespace pa::io {
namespace {

std::filesystem::path write_obj_text(const std::string& name, const std::string& text) {
  const auto path = test::scratch_dir("obj_" + name) / (name + ".obj");
  test::write_text(path, text);
  return path;
}

TEST(ObjScene, ReadsVerticesAndPolygonsInEveryCornerForm) {
  const auto path = write_obj_text("forms",
                                   "# a quad and a triangle\n"
                                   "mtllib none.mtl\n"
                                   "o thing\n"
                                   "v 0 0 0\n"
                                   "v 1 0 0 1.0\n"          // w ignored
                                   "v 1 1 0 0.5 0.5 0.5\n"  // colours ignored
                                   "v 0 1 0\n"
                                   "vt 0 0\n"
                                   "vn 0 0 1\n"
                                   "v 2 0.5 -1.5e-1\n"
                                   "f 1/1/1 2/1/1 3//1 4\n"
                                   "s off\n"
                                   "f 2/1 5 3 # comment after a face\n"
                                   "l 1 2\n");
  const Scene scene = load_scene(path);
  test::expect_quad_and_triangle(scene, path);
  EXPECT_EQ(scene.mesh_node, -1);
  std::vector<Vec3> out(5);
  skin(scene, std::nullopt, 0.0, out);
  EXPECT_EQ(out, scene.rest_positions);  // a static OBJ shows its rest pose as stored
}

TEST(ObjScene, NegativeIndicesCountBackFromTheLastVertex) {
  const auto path = write_obj_text("negative",
                                   "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\n"
                                   "v 5 5 5\nf -1 -2/4/4 -4//2\n");
  const Scene scene = load_scene(path);
  EXPECT_EQ(scene.polygon_indices, (std::vector<uint32_t>{0, 1, 2, 3, 2, 0}));
}

TEST(ObjScene, CrLfLineEndingsAreAccepted) {
  const Scene scene =
      load_scene(write_obj_text("crlf", "v 0 0 0\r\nv 1 0 0\r\nv 0 1 0\r\nf 1 2 3\r\n"));
  EXPECT_EQ(scene.vertex_count, 3u);
  EXPECT_EQ(scene.polygon_indices, (std::vector<uint32_t>{0, 1, 2}));
}

void expect_obj_error(const std::string& name, const std::string& text,
                      const std::string& expected) {
  SCOPED_TRACE(name);
  const auto path = write_obj_text(name, text);
  try {
    load_scene(path);
    ADD_FAILURE() << "loaded";
  } catch (const InputError& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find(path.string() + expected), std::string::npos)
        << "expected \"" << expected << "\" in " << message;
  }
}

TEST(ObjScene, ErrorsNameTheFileAndLine) {
  const std::string tri = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
  expect_obj_error("bad_number", "v 0 0 0\nv 1 zero 0\n", ":2: 'zero' is not a number");
  expect_obj_error("short_vertex", "v 0 0\n", ":1: a vertex needs x y z");
  expect_obj_error("nan", "v 0 nan 0\n", ":1: vertex coordinate 'nan' is not finite");
  expect_obj_error("index_zero", tri + "f 0 1 2\n", ":4: vertex index 0");
  expect_obj_error("index_past", tri + "f 1 2 3\nf 1 2 9\n",
                   ":5: vertex index 9 but the file has 3 vertices");
  expect_obj_error("relative_past", tri + "f -1 -2 -4\n", ":4: relative vertex index -4");
  expect_obj_error("two_corners", tri + "f 1 2\n", ":4: a face needs at least 3 vertices");
  expect_obj_error("bad_corner", tri + "f 1 2 x/1\n", ":4: 'x/1' is not a face corner");
  expect_obj_error("binary", tri + std::string("f 1 2 3\n\0\x01\x02", 11), ":5: binary data");
  expect_obj_error("no_faces", tri, ": no faces");
  expect_obj_error("empty", "", ": no vertices");
}

}  // namespace
}  // namespace pa::io
