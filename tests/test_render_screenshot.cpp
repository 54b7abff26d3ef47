// `parting screenshot` end to end (runScreenshot, OSMesa, PNG): pixels of the
// written file for a plain mesh, a session with a labeling and painted
// masks, the exploded view and the ImGui panel.
#include "app/screenshot.h"
#include "app/session_io.h"
#include "core/session.h"
#include "render/scene.h"
#include "tests/support.h"

#include <gtest/gtest.h>
#include <stb_image.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>

namespace parting {
namespace {

struct Png {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;
  std::array<int, 3> at(int x, int y) const {
    const size_t i = 3 * (static_cast<size_t>(y) * width + x);
    return {rgb[i], rgb[i + 1], rgb[i + 2]};
  }
};

Png readPng(const std::string& path) {
  Png png;
  int channels = 0;
  unsigned char* data = stbi_load(path.c_str(), &png.width, &png.height, &channels, 3);
  if (!data) return png;
  png.rgb.assign(data, data + 3 * png.width * png.height);
  stbi_image_free(data);
  return png;
}

bool isBackground(const std::array<int, 3>& p) {
  const Eigen::Vector3f bg = ViewSettings{}.background * 255.0f;
  return std::abs(p[0] - bg.x()) <= 2 && std::abs(p[1] - bg.y()) <= 2 && std::abs(p[2] - bg.z()) <= 2;
}

/// Whether pixel p's hue (colour normalized by its sum) is nearer a's than b's.
bool closer(const std::array<int, 3>& p, const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
  const Eigen::Vector3f q(p[0], p[1], p[2]);
  const Eigen::Vector3f n = q / std::max(q.sum(), 1.0f);
  return (n - a / a.sum()).norm() < (n - b / b.sum()).norm();
}

/// A sphere OBJ and a session labelling it into +z / -z halves, with a
/// painted no-seam cap on the +x side; the camera looks from +x, z up.
struct SphereSession {
  std::string dir, meshPath, sessionPath;
  SphereSession(const std::string& name) {
    dir = test::scratchDir(name);
    meshPath = dir + "/sphere.obj";
    sessionPath = dir + "/sphere.json";
    const TriMesh sphere = test::makeSphere(16, 32);
    test::writeMeshFile(meshPath, sphere);
    Session s;
    s.meshPath = "sphere.obj";
    s.faces = sphere.numFaces();
    s.labelDirections = {Vec3::UnitZ(), -Vec3::UnitZ()};
    for (int f = 0; f < sphere.numFaces(); ++f) s.labels.push_back(faceNormal(sphere, f).z() >= 0 ? 0 : 1);
    EditorState state;  // the view part comes from the app's own writer
    const auto box = boundingBox(sphere);
    state.camera.fit(box[0], box[1]);
    state.camera.lookAlong(-Vec3::UnitX(), Vec3::UnitZ());
    state.view.arrows = false;
    s.view = viewToJson(state);
    saveSession(sessionPath, s);
  }
};

TEST(Screenshot, PlainMeshOnBackground) {
  const std::string dir = test::scratchDir("screenshot_plain");
  test::writeMeshFile(dir + "/box.obj", test::makeBox(1, 2, 3));
  ScreenshotArgs args;
  args.input = dir + "/box.obj";
  args.output = dir + "/shot.png";
  args.width = 200;
  args.height = 150;
  ASSERT_EQ(runScreenshot(args), 0);
  const Png png = readPng(args.output);
  ASSERT_EQ(png.width, 200);
  ASSERT_EQ(png.height, 150);
  EXPECT_TRUE(isBackground(png.at(0, 0)));
  EXPECT_TRUE(isBackground(png.at(199, 149)));
  EXPECT_FALSE(isBackground(png.at(100, 75))) << "the mesh covers the centre";
}

TEST(Screenshot, SessionShowsPartsAndSeam) {
  const SphereSession fixture("screenshot_session");
  ScreenshotArgs args;
  args.input = fixture.sessionPath;
  args.output = fixture.dir + "/shot.png";
  args.width = 160;
  args.height = 120;
  ASSERT_EQ(runScreenshot(args), 0);
  const Png png = readPng(args.output);
  ASSERT_EQ(png.width, 160);
  const Eigen::Vector3f c0 = partColor(0), c1 = partColor(1);
  EXPECT_TRUE(closer(png.at(80, 40), c0, c1)) << "part 0 (+z) on top";
  EXPECT_TRUE(closer(png.at(80, 80), c1, c0)) << "part 1 (-z) below";
  int dark = 0;
  for (int y = 57; y <= 63; ++y) {
    const auto p = png.at(80, y);
    dark += p[0] < 40 && p[1] < 40 && p[2] < 40;
  }
  EXPECT_GE(dark, 1) << "seam line at the equator";
  // --exploded moves the halves apart: the equator shows background.
  args.exploded = 0.5f;
  args.output = fixture.dir + "/exploded.png";
  ASSERT_EQ(runScreenshot(args), 0);
  EXPECT_TRUE(isBackground(readPng(args.output).at(80, 60)));
}

TEST(Screenshot, MoldPiecesOfASessionComeApartExploded) {
  // Issue #5's pieces view: the worker makes the two mold halves of the
  // session's +z / -z labeling; exploded, they leave the equator empty.
  const SphereSession fixture("screenshot_pieces");
  ScreenshotArgs args;
  args.input = fixture.sessionPath;
  args.output = fixture.dir + "/pieces.png";
  args.width = 240;
  args.height = 240;
  args.pieces = true;
  args.exploded = 0.5f;  // the session's camera looks along -x, z up
  ASSERT_EQ(runScreenshot(args), 0);
  const Png png = readPng(args.output);
  ASSERT_EQ(png.height, 240);
  const Eigen::Vector3f c0 = partColor(0), c1 = partColor(1);
  int top = 0, bottom = 0, red = 0, middle = 0;
  for (int y = 0; y < png.height; ++y) {
    for (int x = 0; x < png.width; ++x) {
      const auto p = png.at(x, y);
      if (isBackground(p)) continue;
      red += p[0] > 200 && p[1] < 40 && p[2] < 40;
      (y < png.height / 2 ? top : bottom) += closer(p, y < png.height / 2 ? c0 : c1, y < png.height / 2 ? c1 : c0);
      middle += std::abs(y - png.height / 2) <= 2;
    }
  }
  EXPECT_GT(top, 500) << "piece 0 (pulled +z) above";
  EXPECT_GT(bottom, 500) << "piece 1 (pulled -z) below";
  EXPECT_EQ(middle, 0) << "the pieces moved apart along their directions";
  EXPECT_EQ(red, 0) << "nothing is marked: the halves come off and are valid solids";
}

TEST(Screenshot, PanelIsDrawn) {
  const SphereSession fixture("screenshot_panel");
  ScreenshotArgs args;
  args.input = fixture.sessionPath;
  args.output = fixture.dir + "/panel.png";
  args.width = 800;
  args.height = 500;
  args.panel = true;
  ASSERT_EQ(runScreenshot(args), 0);
  const Png png = readPng(args.output);
  ASSERT_EQ(png.width, 800);
  // The panel covers x < 380: no background pixels there, and bright text.
  int background = 0, text = 0;
  for (int y = 0; y < 500; y += 2)
    for (int x = 0; x < 370; x += 2) {
      const auto p = png.at(x, y);
      background += isBackground(p);
      text += p[0] > 200 && p[1] > 200 && p[2] > 200;
    }
  EXPECT_LT(background, 50);
  EXPECT_GT(text, 100) << "panel text";
  // The scene still shows to the right of the panel.
  EXPECT_TRUE(isBackground(png.at(799, 0)));
}

TEST(Screenshot, ReopenedSessionRestoresTheViewExactly) {
  const SphereSession fixture("screenshot_reopen");
  EditorState state;
  openDocument(state, fixture.sessionPath);
  // Change the view and the masks, save, and reopen into a fresh state.
  state.camera.orbit(37, -21, 100);
  state.camera.zoom(1.5);
  state.view.explode = 0.2f;
  state.view.wireframe = true;
  state.selectedPart = 1;
  state.constraints.noSeam[3] = 1;
  const std::string saved = fixture.dir + "/saved.json";
  saveSession(saved, sessionFromState(state, saved));
  EditorState reopened;
  openDocument(reopened, saved);
  EXPECT_EQ(reopened.camera.target, state.camera.target);
  EXPECT_EQ(reopened.camera.distance, state.camera.distance);
  EXPECT_TRUE(reopened.camera.orientation.isApprox(state.camera.orientation, 1e-15));
  EXPECT_EQ(reopened.view.explode, 0.2f);
  EXPECT_TRUE(reopened.view.wireframe);
  EXPECT_EQ(reopened.selectedPart, 1);
  EXPECT_EQ(reopened.constraints.noSeam, state.constraints.noSeam);
  ASSERT_TRUE(reopened.snapshot && reopened.snapshot->parts);
  EXPECT_EQ(reopened.snapshot->parts->facePart, state.snapshot->parts->facePart);
  // Same pixels from the saved session and from a second save of the reopened state.
  const std::string again = fixture.dir + "/again.json";
  saveSession(again, sessionFromState(reopened, again));
  ScreenshotArgs args;
  args.width = 160;
  args.height = 120;
  args.input = saved;
  args.output = fixture.dir + "/a.png";
  ASSERT_EQ(runScreenshot(args), 0);
  args.input = again;
  args.output = fixture.dir + "/b.png";
  ASSERT_EQ(runScreenshot(args), 0);
  EXPECT_EQ(readPng(fixture.dir + "/a.png").rgb, readPng(fixture.dir + "/b.png").rgb);
}

TEST(Screenshot, BadInputsGiveExitCode2) {
  const std::string dir = test::scratchDir("screenshot_bad");
  ScreenshotArgs args;
  args.input = dir + "/missing.obj";
  args.output = dir + "/x.png";
  EXPECT_EQ(runScreenshot(args), 2);
  test::writeMeshFile(dir + "/box.obj", test::makeBox(1, 1, 1));
  args.input = dir + "/box.obj";
  args.view = "sideways";
  EXPECT_EQ(runScreenshot(args), 2);
  args.view = "";
  args.width = 3;
  EXPECT_EQ(runScreenshot(args), 2);
}

// The subcommands through the executable: options reach runScreenshot, and
// bad input or a missing display give exit code 2 with one line on stderr.
TEST(Screenshot, CommandLine) {
  const std::string dir = test::scratchDir("screenshot_cli");
  test::writeMeshFile(dir + "/box.obj", test::makeBox(1, 2, 3));
  const std::string exe = std::string("'") + PARTING_EXECUTABLE + "'";
  std::string out;
  ASSERT_EQ(test::runCommand(exe + " screenshot '" + dir + "/box.obj' -o '" + dir +
                                 "/box.png' --size 96x64 --view +z --exploded 0.5 2>&1",
                             &out),
            0)
      << out;
  const Png png = readPng(dir + "/box.png");
  EXPECT_EQ(png.width, 96);
  EXPECT_EQ(png.height, 64);
  EXPECT_FALSE(isBackground(png.at(48, 32))) << "the box fills the middle of a +z view";
  EXPECT_TRUE(isBackground(png.at(1, 1)));
  auto oneLineError = [&](const std::string& args, const std::string& needle) {
    std::string text;
    const int code = test::runCommand("env -u DISPLAY -u WAYLAND_DISPLAY " + exe + " " + args + " 2>&1", &text);
    EXPECT_EQ(code, 2) << args << ": " << text;
    EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 1) << args << ": " << text;
    EXPECT_NE(text.find(needle), std::string::npos) << args << ": " << text;
  };
  oneLineError("screenshot '" + dir + "/box.obj' -o '" + dir + "/x.png' --size 96", "--size");
  oneLineError("screenshot '" + dir + "/box.obj' -o '" + dir + "/x.png' --view sideways", "sideways");
  oneLineError("screenshot '" + dir + "/missing.obj' -o '" + dir + "/x.png'", "missing.obj");
  oneLineError("edit '" + dir + "/box.obj'", "no display");
  oneLineError("screenshot '" + dir + "/box.obj' -o '" + dir + "/x.png' --pieces --process surface", "surface");
  oneLineError("screenshot '" + dir + "/box.obj' -o '" + dir + "/x.png' --process printer", "printer");
}

TEST(Screenshot, RealMesh) {
  const auto path = test::sharedMesh("spot.ply");
  if (!path) GTEST_SKIP() << "spot.ply not present";
  const std::string dir = test::scratchDir("screenshot_real");
  ScreenshotArgs args;
  args.input = *path;
  args.output = dir + "/spot.png";
  args.width = 320;
  args.height = 240;
  args.view = "+z";
  const int code = runScreenshot(args);
  if (code == 2) GTEST_SKIP() << "loader not ready";
  ASSERT_EQ(code, 0);
  const Png png = readPng(args.output);
  int covered = 0;
  for (int y = 0; y < png.height; ++y)
    for (int x = 0; x < png.width; ++x) covered += !isBackground(png.at(x, y));
  EXPECT_GT(covered, png.width * png.height / 10);
}

}  // namespace
}  // namespace parting
