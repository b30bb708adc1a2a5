// `pointanim render` end to end: the real host and plugin on the sample arm, every picture
// decoded with stb_image and checked pixel by pixel where the property allows it.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>

#include <pointanim/io.hpp>
#include <pointanim/render.hpp>

extern char** environ;

namespace pa::render {
namespace {

namespace fs = std::filesystem;

const fs::path source_dir = PA_SOURCE_DIR;
const fs::path arm = source_dir / "sample_scenes" / "arm" / "arm.gltf";
const fs::path elbow_fix = source_dir / "sample_scenes" / "arm" / "sessions" / "elbow_fix.json";
const fs::path simple_skin = source_dir / "sample_scenes" / "SimpleSkin" / "SimpleSkin.gltf";

struct HostRun {
  int status = -1;
  std::string out, err;
};

class RenderCommand : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::path(PA_BINARY_DIR) / "tests" / "render" / "cli" / info->name();
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    if (!HasFailure())
      fs::remove_all(dir_);
  }

  fs::path tmp(const std::string& name) const { return dir_ / name; }

  // Runs the host with `args` (optionally pinned to CPU 0 with taskset), capturing its output.
  HostRun run(std::vector<std::string> args, bool one_cpu = false) const {
    args.insert(args.begin(), PA_HOST_EXE);
    if (one_cpu)
      args.insert(args.begin(), {"taskset", "-c", "0"});
    std::vector<char*> argv;
    for (std::string& a : args)
      argv.push_back(a.data());
    argv.push_back(nullptr);
    const std::string out = (dir_ / "stdout.txt").string(), err = (dir_ / "stderr.txt").string();
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addopen(&actions, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    pid_t pid = 0;
    HostRun result;
    if (posix_spawnp(&pid, argv[0], &actions, nullptr, argv.data(), environ) == 0) {
      int status = 0;
      waitpid(pid, &status, 0);
      result.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    }
    posix_spawn_file_actions_destroy(&actions);
    result.out = io::read_file(out);
    result.err = io::read_file(err);
    return result;
  }

  // Runs and expects success; returns the decoded --out picture.
  Image render(std::vector<std::string> args, const std::string& name, bool one_cpu = false) {
    const fs::path out = tmp(name);
    args.insert(args.end(), {"--out", out.string()});
    const HostRun r = run(args, one_cpu);
    EXPECT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.out.find("rendered " + out.string()), std::string::npos) << r.out;
    EXPECT_EQ(r.err, "");
    return read_png(out);
  }

  static Image read_png(const fs::path& path) {
    const std::string bytes = io::read_file(path);
    return decode_png(std::span(bytes.data(), bytes.size()), path.string());
  }

  fs::path write(const std::string& name, const std::string& text) const {
    const fs::path path = tmp(name);
    std::ofstream(path) << text;
    return path;
  }

  // The elbow-fix session's camera, with no strokes: replaying it gives an empty layer.
  fs::path camera_only_session() const {
    return write("camera_only.json", R"({"format": "pointanim-session", "version": 1,
      "viewport": {"width": 480, "height": 270},
      "events": [{"type": "camera", "eye": [1.0, 0.35, 4.0], "target": [1.0, 0.35, 0.0],
                  "up": [0.0, 1.0, 0.0], "fov_y_deg": 40.0}]})");
  }

  fs::path dir_;
};

bool halves_identical(const Image& image) {
  const uint32_t half = image.width() / 2;
  for (uint32_t y = 0; y < image.height(); ++y) {
    for (uint32_t x = 0; x < half; ++x) {
      if (image.at(x, y) != image.at(x + half, y))
        return false;
    }
  }
  return true;
}

size_t count_if(const Image& image, const std::function<bool(uint32_t, uint32_t)>& predicate) {
  size_t n = 0;
  for (uint32_t y = 0; y < image.height(); ++y) {
    for (uint32_t x = 0; x < image.width(); ++x)
      n += predicate(x, y) ? 1 : 0;
  }
  return n;
}

TEST_F(RenderCommand, SessionPictureDecodesAndIsDeterministic) {
  const std::vector<std::string> args = {"render", arm.string(), elbow_fix.string(), "--frame",
                                         "30"};
  const Image first = render(args, "a.png");
  const Image second = render(args, "b.png");
  EXPECT_EQ(io::read_file(tmp("a.png")), io::read_file(tmp("b.png")));
  const Image one_cpu = render(args, "c.png", true);
  EXPECT_EQ(io::read_file(tmp("a.png")), io::read_file(tmp("c.png")));
  // The session's viewport, the background gradient at the left edge (below the caption), and
  // the arm in the middle.
  ASSERT_EQ(first.width(), 960u);
  ASSERT_EQ(first.height(), 540u);
  for (uint32_t y = 60; y < 540; y += 40)
    EXPECT_EQ(first.at(2, y), background_colour(y, 540)) << y;
  const size_t mesh_pixels = count_if(
      first, [&](uint32_t x, uint32_t y) { return first.at(x, y) != background_colour(y, 540); });
  EXPECT_GT(mesh_pixels, 20000u);
  EXPECT_LT(mesh_pixels, 960u * 540u / 2);
}

TEST_F(RenderCommand, SizeOptionsKeepTheAspect) {
  const Image w = render({"render", arm.string(), "--frame", "0", "--width", "320"}, "w.png");
  EXPECT_EQ(w.width(), 320u);
  EXPECT_EQ(w.height(), 180u);  // 960 x 540's aspect
  const Image both = render(
      {"render", arm.string(), "--frame", "0", "--width", "100", "--height", "300"}, "b.png");
  EXPECT_EQ(both.width(), 100u);
  EXPECT_EQ(both.height(), 300u);
}

TEST_F(RenderCommand, EmptyLayerCompareHasIdenticalHalves) {
  const fs::path session = camera_only_session();
  const Image from_session =
      render({"render", arm.string(), session.string(), "--frame", "30", "--compare"}, "s.png");
  EXPECT_EQ(from_session.width(), 960u);  // two 480 x 270 panels
  EXPECT_EQ(from_session.height(), 270u);
  EXPECT_TRUE(halves_identical(from_session));
  // The same with a saved (empty) layer file and the framing default camera, heat and axes.
  const fs::path layer = tmp("empty.layer.json");
  const HostRun replay = run({"replay", arm.string(), session.string(), "--keys", layer.string()});
  ASSERT_EQ(replay.status, 0) << replay.err;
  const Image from_layer =
      render({"render", arm.string(), layer.string(), "--frame", "40", "--compare", "--heat",
              "--frames-axes", "489,10", "--trail", "489"},
             "l.png");
  EXPECT_EQ(from_layer.width(), 1920u);
  EXPECT_GT(from_layer.height(), 540u);  // the legend strip
  Image top(1920, 540);
  paste(top, from_layer, 0, 0);
  EXPECT_TRUE(halves_identical(top));
}

TEST_F(RenderCommand, CompareDiffersOnlyWhereTheLayerActs) {
  // Frames 0..12 are exactly the skinned arm (the session erases the layer at 12); frame 48
  // holds the key.
  const std::vector<std::string> args = {"render",    arm.string(), elbow_fix.string(),
                                         "--compare", "--width",    "480"};
  auto at = [&](const char* frame, const char* name) {
    std::vector<std::string> a = args;
    a.insert(a.end(), {"--frame", frame});
    return render(a, name);
  };
  EXPECT_TRUE(halves_identical(at("6", "f6.png")));
  EXPECT_TRUE(halves_identical(at("12", "f12.png")));
  const Image keyed = at("48", "f48.png");
  EXPECT_FALSE(halves_identical(keyed));
  EXPECT_EQ(keyed.width(), 960u);
  EXPECT_EQ(keyed.height(), 270u);
}

// The heat picture differs from the plain one exactly at pixels where some sample ray hits a
// triangle with a displaced corner (recomputed here with the same ray caster on the frame's
// displayed positions, which `replay --pc2` gives).
TEST_F(RenderCommand, HeatIsOffClayExactlyWhereTheLayerMovesVertices) {
  const int frame = 30;
  const fs::path pc2 = tmp("f30.pc2");
  const HostRun replay =
      run({"replay", arm.string(), elbow_fix.string(), "--pc2", pc2.string(), "--frames", "30:30"});
  ASSERT_EQ(replay.status, 0) << replay.err;
  const io::PointCache cache = io::read_pc2(pc2);
  const io::Scene scene = io::load_scene(arm);
  ASSERT_EQ(cache.points, scene.vertex_count);
  std::vector<Vec3> displayed(scene.vertex_count), skinned(scene.vertex_count);
  for (uint32_t i = 0; i < scene.vertex_count; ++i)
    displayed[i] = {cache.xyz[3 * i], cache.xyz[3 * i + 1], cache.xyz[3 * i + 2]};
  io::skin(scene, 0u, frame / 24.0, skinned);
  const std::vector<float> offsets = offset_lengths(skinned, displayed);
  const size_t moved = std::count_if(offsets.begin(), offsets.end(), [](float d) { return d > 0; });
  ASSERT_GT(moved, 10u);
  ASSERT_LT(moved, scene.vertex_count / 4);

  const io::Session session = io::load_session(elbow_fix);
  const auto& camera = std::get<io::CameraEvent>(session.events.front());
  View view;
  view.camera = camera.camera;
  view.width = session.width;
  view.height = session.height;
  const auto triangles =
      fan_triangles(scene.vertex_count, scene.polygon_sizes, scene.polygon_indices);
  const Raycaster raycaster;
  const Hits hits = raycaster.cast({displayed, triangles}, view, 2);

  const std::vector<std::string> args = {"render", arm.string(), elbow_fix.string(), "--frame",
                                         "30"};
  const Image plain = render(args, "plain.png");
  std::vector<std::string> heat_args = args;
  heat_args.push_back("--heat");
  const Image heat = render(heat_args, "heat.png");
  ASSERT_EQ(heat.width(), 960u);
  ASSERT_GT(heat.height(), 540u);

  size_t hot = 0;
  for (uint32_t y = 0; y < 540; ++y) {
    for (uint32_t x = 0; x < 960; ++x) {
      bool shows_offset = false;
      for (uint32_t j = 0; j < 2; ++j) {
        for (uint32_t i = 0; i < 2; ++i) {
          const size_t k = size_t{2 * y + j} * hits.width + (2 * x + i);
          if (hits.triangle[k] == no_hit)
            continue;
          const glm::uvec3 t = triangles[hits.triangle[k]];
          const double w[3] = {1.0 - double{hits.u[k]} - double{hits.v[k]}, hits.u[k], hits.v[k]};
          for (int c = 0; c < 3; ++c)
            shows_offset = shows_offset || (offsets[t[c]] > 0.0f && w[c] > 0.0);
        }
      }
      if (shows_offset) {
        EXPECT_NE(heat.at(x, y), plain.at(x, y)) << x << "," << y;
        ++hot;
      } else {
        ASSERT_EQ(heat.at(x, y), plain.at(x, y)) << x << "," << y;
      }
    }
  }
  EXPECT_GT(hot, 500u);
  // The largest offset is named on stdout and the legend strip is below the picture.
  const HostRun again = run({"render", arm.string(), elbow_fix.string(), "--frame", "30", "--heat",
                             "--out", tmp("again.png").string()});
  EXPECT_NE(again.out.find("largest offset 0.05"), std::string::npos) << again.out;
}

TEST_F(RenderCommand, ContactSheetGridMarksKeyedFrames) {
  const Image sheet = render(
      {"render", arm.string(), elbow_fix.string(), "--frames-sheet", "0:48:12"}, "sheet.png");
  // 5 frames: 3 columns of 320 x 180 panels with 4-pixel gaps.
  ASSERT_EQ(sheet.width(), 3u * 324u + 4u);
  ASSERT_EQ(sheet.height(), 2u * 184u + 4u);
  const Rgb key{236, 112, 20}, paper{214, 214, 210};
  // Frames 12 (cell 1) and 48 (cell 4) are keys: orange around them; frame 24 (cell 2) is not.
  EXPECT_EQ(sheet.at(4 + 324 - 2, 100), key);              // between cells 0 and 1
  EXPECT_EQ(sheet.at(sheet.width() - 2, 100), paper);      // right of cell 2
  EXPECT_EQ(sheet.at(4 + 324 + 324 - 2, 184 + 100), key);  // between cells 4 and the empty 5
  const Image with_compare = render({"render", arm.string(), elbow_fix.string(), "--frames-sheet",
                                     "0:48:12", "--compare", "--heat"},
                                    "sheet_compare.png");
  EXPECT_EQ(with_compare.width(), 3u * 324u + 4u);  // pairs of 160 x 90 panels
  EXPECT_GT(with_compare.height(), 2u * 94u + 4u);  // and the legend
}

TEST_F(RenderCommand, TrailAndAxesOverlays) {
  const std::vector<std::string> base = {
      "render", arm.string(), elbow_fix.string(), "--frame", "30", "--width", "480"};
  const Image plain = render(base, "plain.png");
  std::vector<std::string> overlay = base;
  overlay.insert(overlay.end(), {"--trail", "489"});
  const Image trailed = render(overlay, "trailed.png");
  EXPECT_NE(trailed, plain);
  // The layer's path is orange somewhere.
  EXPECT_GT(count_if(trailed,
                     [&](uint32_t x, uint32_t y) {
                       return trailed.at(x, y) == Rgb{232, 98, 8};
                     }),
            20u);

  // With --trail-out the main picture is the plain one and the trail goes to its own file.
  std::vector<std::string> svg = overlay;
  svg.insert(svg.end(), {"--trail-out", tmp("trail.svg").string()});
  EXPECT_EQ(render(svg, "with_svg.png"), plain);
  const std::string text = io::read_file(tmp("trail.svg"));
  EXPECT_EQ(text.rfind("<?xml", 0), 0u);
  EXPECT_NE(text.find("vertex 489, frames 0..48"), std::string::npos);
  EXPECT_NE(text.find("key at frame 48"), std::string::npos);
  EXPECT_NE(text.find("data:image/png;base64,"), std::string::npos);
  std::vector<std::string> png = overlay;
  png.insert(png.end(), {"--trail-out", tmp("trail.png").string()});
  render(png, "with_png.png");
  const Image trail_png = read_png(tmp("trail.png"));
  EXPECT_EQ(trail_png.width(), 480u);
  EXPECT_EQ(trail_png.height(), 270u);

  std::vector<std::string> axes = base;
  axes.insert(axes.end(), {"--frames-axes", "489,480,10"});
  const Image framed = render(axes, "axes.png");
  EXPECT_GT(count_if(framed,
                     [&](uint32_t x, uint32_t y) {
                       return framed.at(x, y) == Rgb{218, 36, 36};
                     }),
            5u);
}

// The rows the caption ("frame 30") may take at the top of a 270-pixel panel; the arm is drawn
// far below them with the session's camera.
constexpr uint32_t caption_rows = 24;

struct PixelBox {
  double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
};

// The box of the pixels that are not background, below the caption.
PixelBox drawn_box(const Image& image) {
  PixelBox box;
  for (uint32_t y = caption_rows; y < image.height(); ++y) {
    for (uint32_t x = 0; x < image.width(); ++x) {
      if (image.at(x, y) == background_colour(y, image.height()))
        continue;
      box = {std::min(box.x0, double(x)), std::min(box.y0, double(y)),
             std::max(box.x1, double(x + 1)), std::max(box.y1, double(y + 1))};
    }
  }
  return box;
}

// The box of the skinned vertices projected with the spec's camera (click-session-v1 "Camera
// and rays": the camera of camera_only_session) computed here, with --zoom Z narrowing the field
// of view as docs/render.md says (tan(fov'/2) = tan(fov/2) / Z).
PixelBox projected_box(const std::vector<Vec3>& positions, double zoom, double width,
                       double height) {
  const DVec3 eye(1.0, 0.35, 4.0), target(1.0, 0.35, 0.0), up(0.0, 1.0, 0.0);
  const DVec3 f = glm::normalize(target - eye), r = glm::normalize(glm::cross(f, up));
  const DVec3 u = glm::cross(r, f);
  const double t = std::tan(20.0 * std::numbers::pi / 180.0) / zoom, aspect = width / height;
  PixelBox box;
  for (const Vec3& p : positions) {
    const DVec3 d = DVec3(p) - eye;
    const double sx = glm::dot(d, r) / glm::dot(d, f), sy = glm::dot(d, u) / glm::dot(d, f);
    const double x = (sx / (t * aspect) + 1) * width / 2, y = (1 - sy / t) * height / 2;
    box = {std::min(box.x0, x), std::min(box.y0, y), std::max(box.x1, x), std::max(box.y1, y)};
  }
  return box;
}

void expect_same_box(const PixelBox& drawn, const PixelBox& projected, const std::string& what) {
  // The drawn box holds every pixel a sample ray of the surface hits, so it is the projected
  // box rounded out to whole pixels; two pixels allow for the 2 x 2 samples and the anti-aliased
  // rim. Wrong options move it by tens of pixels.
  EXPECT_NEAR(drawn.x0, projected.x0, 2.0) << what;
  EXPECT_NEAR(drawn.x1, projected.x1, 2.0) << what;
  EXPECT_NEAR(drawn.y0, projected.y0, 2.0) << what;
  EXPECT_NEAR(drawn.y1, projected.y1, 2.0) << what;
  EXPECT_GT(projected.y0, caption_rows + 10.0) << what;
}

bool same_below_caption(const Image& a, const Image& b) {
  if (a.width() != b.width() || a.height() != b.height())
    return false;
  for (uint32_t y = caption_rows; y < a.height(); ++y)
    for (uint32_t x = 0; x < a.width(); ++x)
      if (a.at(x, y) != b.at(x, y))
        return false;
  return true;
}

// --zoom, --fps and --animation with valid values (BadInputIsExitTwoAndWritesNothing only tries
// refused ones): the drawn arm covers the pixels of its skinned vertices projected here with
// the session's camera, the zoom and the pose of frame / fps of the chosen animation. Planted
// (render_command.cpp, reverted): the zoom, the rate or the animation option not reaching the
// view or the skinning each failed this test.
TEST_F(RenderCommand, ZoomFpsAndAnimationWithValidValues) {
  const io::Scene scene = io::load_scene(arm);
  std::vector<Vec3> skinned(scene.vertex_count);
  const fs::path session = camera_only_session();  // 480 x 270
  const std::string a = arm.string(), s = session.string();

  for (const double zoom : {1.0, 2.0}) {
    std::ostringstream text;
    text << zoom;
    const Image picture = render({"render", a, s, "--frame", "0", "--zoom", text.str()},
                                 "zoom" + text.str() + ".png");
    ASSERT_EQ(picture.width(), 480u);
    io::skin(scene, 0u, 0.0, skinned);
    expect_same_box(drawn_box(picture), projected_box(skinned, zoom, 480, 270),
                    "--zoom " + text.str());
  }

  // bend180 at frame 48 folds the forearm back (its tip to (0, -0.25, 0)); by name or index.
  const Image folded =
      render({"render", a, s, "--frame", "48", "--animation", "bend180"}, "bend180.png");
  io::skin(scene, 1u, 2.0, skinned);
  expect_same_box(drawn_box(folded), projected_box(skinned, 1.0, 480, 270), "bend180");
  render({"render", a, s, "--frame", "48", "--animation", "1"}, "animation1.png");
  EXPECT_EQ(io::read_file(tmp("animation1.png")), io::read_file(tmp("bend180.png")));
  const Image bend90 = render({"render", a, s, "--frame", "48"}, "bend90.png");
  EXPECT_FALSE(same_below_caption(bend90, folded));

  // --fps 30: frame 30 is the pose at 1 s, frame 24 at the default 24 fps (only the caption
  // differs), not frame 30 at 24 fps.
  const Image at30 = render({"render", a, s, "--frame", "30", "--fps", "30"}, "fps30.png");
  io::skin(scene, 0u, 1.0, skinned);
  expect_same_box(drawn_box(at30), projected_box(skinned, 1.0, 480, 270), "--fps 30");
  EXPECT_TRUE(same_below_caption(at30, render({"render", a, s, "--frame", "24"}, "f24.png")));
  EXPECT_FALSE(same_below_caption(at30, render({"render", a, s, "--frame", "30"}, "f30.png")));
}

TEST_F(RenderCommand, BadInputIsExitTwoAndWritesNothing) {
  const fs::path out = tmp("out.png");
  const fs::path existing = tmp("existing.png");
  const std::string before = "an older picture";
  std::ofstream(existing) << before;
  const fs::path not_json = write("not_json.json", "{\"format\": ");
  const fs::path other = write("other.json", R"({"format": "something-else", "version": 1})");
  const fs::path no_format = write("no_format.json", R"({"version": 1, "deep": [[[[1]]]]})");
  const fs::path array = write("array.json", "[1, 2]");
  const fs::path bad_session = write("bad_session.json", R"({"format": "pointanim-session",
      "version": 1, "viewport": {"width": 10, "height": 10}, "events": [{"type": "jump"}]})");
  const fs::path layer = tmp("arm.layer.json");
  ASSERT_EQ(run({"replay", arm.string(), elbow_fix.string(), "--keys", layer.string()}).status, 0);

  const std::string a = arm.string();
  const struct {
    std::vector<std::string> args;
    std::string needle;
  } cases[] = {
      {{"render", "no/such/scene.gltf", "--frame", "0"}, "no/such/scene.gltf"},
      {{"render", a, not_json.string(), "--frame", "0"}, "not JSON"},
      {{"render", a, other.string(), "--frame", "0"}, "something-else"},
      {{"render", a, no_format.string(), "--frame", "0"}, "no \"format\""},
      {{"render", a, array.string(), "--frame", "0"}, "not a JSON object"},
      {{"render", a, bad_session.string(), "--frame", "0"}, "event 0"},
      {{"render", simple_skin.string(), layer.string(), "--frame", "0"}, "arm.layer.json"},
      {{"render", a}, "--frame"},
      {{"render", a, "--frame", "x"}, "--frame"},
      {{"render", a, "--frames-sheet", "5:1:1"}, "--frames-sheet"},
      {{"render", a, "--frames-sheet", "0:10:0"}, "step"},
      {{"render", a, "--frames-sheet", "0:1000:1"}, "more than 100"},
      {{"render", a, "--frames-sheet", "0:a:1"}, "--frames-sheet"},
      {{"render", a, "--frame", "0", "--trail", "986"}, "986 vertices"},
      {{"render", a, "--frame", "0", "--trail", "1", "--frames", "0:200000"}, "--frames A:B"},
      {{"render", a, "--frame", "0", "--frames-axes", "1,x"}, "--frames-axes"},
      {{"render", a, "--frame", "0", "--frames-axes", "-1"}, "--frames-axes"},
      {{"render", a, "--frame", "0", "--width", "0"}, "--width"},
      {{"render", a, "--frame", "0", "--height", "5000"}, "--height"},
      {{"render", a, "--frame", "0", "--zoom", "0"}, "--zoom"},
      {{"render", a, "--frame", "0", "--fps", "-1"}, "--fps"},
      {{"render", a, "--frame", "0", "--frames", "3:1"}, "--frames"},
      {{"render", a, "--frame", "0", "--animation", "dance"}, "dance"},
      {{"render", a, "--frame", "0", "--trail-out", tmp("t.svg").string()}, "--trail"},
      {{"render", a, "--frame", "0", "--trail", "1", "--trail-out", tmp("t.gif").string()},
       ".svg or .png"},
  };
  for (const auto& c : cases) {
    std::vector<std::string> args = c.args;
    args.insert(args.end(), {"--out", out.string()});
    const HostRun r = run(args);
    EXPECT_EQ(r.status, 2) << c.needle << "\n" << r.err;
    EXPECT_NE(r.err.find(c.needle), std::string::npos) << c.needle << "\n" << r.err;
    EXPECT_NE(r.err.find("pointanim: error: "), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out)) << c.needle;
  }
  // Output paths: not PNG, a missing folder, a folder; an existing picture is never touched.
  for (const std::string& bad_out :
       {tmp("x.jpg").string(), tmp("missing/x.png").string(), dir_.string()}) {
    const HostRun r = run({"render", a, "--frame", "0", "--out", bad_out});
    EXPECT_EQ(r.status, 2) << bad_out << "\n" << r.err;
    EXPECT_NE(r.err.find("--out"), std::string::npos) << r.err;
  }
  const HostRun r =
      run({"render", a, "--frame", "0", "--trail", "99999", "--out", existing.string()});
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(io::read_file(existing), before);
  size_t files = 0;
  for (const auto& entry : fs::directory_iterator(dir_))
    files += entry.path().extension() == ".png" ? 1 : 0;
  EXPECT_EQ(files, 1u);  // existing.png only: no temporary left behind
}

}  // namespace
}  // namespace pa::render
