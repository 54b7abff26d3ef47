// The editor's scripted end-to-end run on a real mesh with the paper's
// defaults (600 directions), under Xvfb (re-runs itself under xvfb-run),
// followed by a headless screenshot of the saved session with the panel.
#include "app/editor.h"
#include "app/screenshot.h"
#include "app/session_io.h"
#include "core/session.h"
#include "tests/support.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <fstream>

namespace parting {
namespace {

bool noSeamThrough(const MeshTopology& topo, const std::vector<int>& labels, const std::vector<uint8_t>& mask) {
  for (int e = 0; e < topo.numEdges(); ++e) {
    const auto [f, g] = topo.edgeFaces[e];
    if (g >= 0 && (mask[f] || mask[g]) && labels[f] != labels[g]) return false;
  }
  return true;
}

TEST(EditorSlow, RealMeshScriptedSession) {
  const auto mesh = test::sharedMesh("bimba.ply");
  if (!mesh) GTEST_SKIP() << "bimba.ply not present";
  if (!std::getenv("PARTING_UNDER_XVFB")) {
    char self[4096] = {};
    ASSERT_GT(readlink("/proc/self/exe", self, sizeof self - 1), 0);
    int code = -1;
    for (int attempt = 0; attempt < 3; ++attempt) {  // xvfb-run -a races with other servers starting
      std::string output;
      code = test::runCommand("PARTING_UNDER_XVFB=1 xvfb-run -a -s '-screen 0 1280x1024x24' '" + std::string(self) +
                                  "' --gtest_filter=EditorSlow.* 2>&1",
                              &output);
      std::printf("%s\n", output.c_str());
      if (output.find("no display available") == std::string::npos) break;
    }
    EXPECT_EQ(code, 0);
    return;
  }
  const std::string dir = test::scratchDir("editor_slow");
  std::ofstream(dir + "/script.txt") << "load " << *mesh << "\n"
                                     << "wait_converged 1200\n"
                                        "save " << dir << "/before.json\n"
                                        "brush no-seam\nradius 0.02\nstroke_across_seam 5\nwait 0.5\n"
                                        "wait_converged 1200\n"
                                        "save " << dir << "/after.json\nquit\n";
  EditorArgs args;
  args.script = dir + "/script.txt";
  args.frameLog = dir + "/frames.json";
  args.width = 1000;
  args.height = 640;
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_EQ(runEditor(args), 0);
  std::printf("scripted session on bimba: %.1f s\n",
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  const Session after = loadSession(dir + "/after.json");
  const auto prepared = loadPreparedMesh(*mesh);
  ASSERT_FALSE(after.labels.empty());
  EXPECT_TRUE(noSeamThrough(prepared->topology, after.labels, after.constraints.noSeam));
  std::ifstream frames(dir + "/frames.json");
  std::printf("frames: %s\n", std::string(std::istreambuf_iterator<char>(frames), {}).c_str());
  ScreenshotArgs shot;
  shot.input = dir + "/after.json";
  shot.output = dir + "/after.png";
  shot.panel = true;
  EXPECT_EQ(runScreenshot(shot), 0);
  shot.panel = false;
  shot.exploded = 0.3f;
  shot.output = dir + "/after_exploded.png";
  EXPECT_EQ(runScreenshot(shot), 0);
}

}  // namespace
}  // namespace parting
