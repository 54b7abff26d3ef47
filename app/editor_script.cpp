#include "app/editor_script.h"

#include "core/errors.h"
#include "core/session.h"
#include "app/session_io.h"

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

namespace parting {
namespace {

const std::set<std::string> kCommands = {"load",  "set",    "brush",   "radius",  "view",          "stroke",
                                         "erase_stroke", "stroke_across_seam", "undo", "redo", "run", "stop",
                                         "restart", "deform", "pieces", "orbit", "wait", "wait_converged", "wait_sets",
                                         "wait_pieces", "save",
                                         "export", "quit"};

double number(const std::vector<std::string>& w, size_t i, double fallback) {
  return i < w.size() ? std::stod(w[i]) : fallback;
}

Eigen::Vector2d toPixels(const Camera& camera, const Vec3& p, const Eigen::Vector2i& size) {
  const Eigen::Matrix4f m = camera.projection(double(size.x()) / size.y()) * camera.view();
  const Eigen::Vector4f clip = m * Eigen::Vector4f(float(p.x()), float(p.y()), float(p.z()), 1.0f);
  return {(clip.x() / clip.w() + 1.0) * 0.5 * size.x(), (1.0 - clip.y() / clip.w()) * 0.5 * size.y()};
}

/// Frames a seam edge between parts 0 and 1 (the one nearest the middle of
/// their common seam) and returns in `path` the world points of a stroke
/// across it, vertically on screen; "" or the reason there is none.
std::string aimAcrossSeam(ScriptHost& host, double lengthInRadii, std::vector<Vec3>& path) {
  EditorState& s = host.state();
  const Snapshot* snap = s.snapshot.get();
  if (!s.mesh || !snap || !snap->parts) return "stroke_across_seam: no labeling yet";
  const TriMesh& mesh = s.mesh->loaded.mesh;
  const MeshTopology& topo = s.mesh->topology;
  const std::vector<int>& part = snap->parts->facePart;
  std::vector<int> edges;
  Vec3 mean = Vec3::Zero();
  for (int e = 0; e < topo.numEdges(); ++e) {
    const auto [f, g] = topo.edgeFaces[e];
    if (g < 0 || part[f] == part[g] || std::min(part[f], part[g]) != 0 || std::max(part[f], part[g]) != 1) continue;
    edges.push_back(e);
    mean += 0.5 * (mesh.V[topo.edgeVertices[e][0]] + mesh.V[topo.edgeVertices[e][1]]);
  }
  if (edges.empty()) return "stroke_across_seam: parts 0 and 1 share no seam";
  mean /= static_cast<double>(edges.size());
  int best = edges[0];
  double bestDistance = 1e300;
  for (int e : edges) {
    const double d = (0.5 * (mesh.V[topo.edgeVertices[e][0]] + mesh.V[topo.edgeVertices[e][1]]) - mean).norm();
    if (d < bestDistance) bestDistance = d, best = e;
  }
  const Vec3 a = mesh.V[topo.edgeVertices[best][0]], b = mesh.V[topo.edgeVertices[best][1]];
  const Vec3 mid = 0.5 * (a + b);
  const Vec3 n = (faceNormal(mesh, topo.edgeFaces[best][0]) + faceNormal(mesh, topo.edgeFaces[best][1])).normalized();
  const Vec3 across = n.cross((b - a).normalized()).normalized();
  const double length = lengthInRadii * s.brush.radius;
  s.camera.target = mid;
  s.camera.lookAlong(-n, across);
  s.camera.distance = std::max(length / (0.8 * std::tan(s.camera.fovYDegrees * 3.14159265358979 / 360.0)),
                               4.0 * s.brush.radius);
  path.clear();
  constexpr int kSteps = 24;
  for (int k = 0; k <= kSteps; ++k) path.push_back(mid + across * (length * (double(k) / kSteps - 0.5)) + n * 1e-3 * s.brush.radius);
  return "";
}

void setOption(EditorState& s, const std::string& name, const std::string& value) {
  const PipelineOptions before = s.options;
  PipelineOptions& o = s.options;
  if (name == "gamma") o.gamma = std::stod(value);
  else if (name == "lambda") o.lambda = std::stod(value);
  else if (name == "directions") o.directions = std::stoi(value);
  else if (name == "restarts") o.restarts = std::stoi(value);
  else if (name == "seed") o.seed = std::stoull(value);
  else if (name == "shell") o.shell = std::stoi(value) != 0;
  else if (name == "arap_iterations") o.arapIterations = std::stoi(value);
  else if (name == "process") {
    const std::optional<Process> p = parseProcess(value);
    if (!p) throw InputError("script: unknown process '" + value + "' (mold, mill, print or surface)");
    o.process = *p;
  } else throw InputError("script: unknown parameter '" + name + "'");
  commitOptionsChange(s, before, name);
}

}  // namespace

EditorScript EditorScript::load(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "cannot open script");
  EditorScript script;
  script.path_ = path;
  std::string text;
  for (int number = 1; std::getline(in, text); ++number) {
    if (const size_t hash = text.find('#'); hash != std::string::npos) text.resize(hash);
    std::istringstream words(text);
    Line line{number, {}};
    for (std::string w; words >> w;) line.words.push_back(w);
    if (line.words.empty()) continue;
    if (!kCommands.count(line.words[0])) {
      throw InputError(path, "line " + std::to_string(number) + ": unknown command '" + line.words[0] + "'");
    }
    script.lines_.push_back(std::move(line));
  }
  return script;
}

void EditorScript::tick(ScriptHost& host, double now) {
  while (next_ < lines_.size() && error_.empty()) {
    const Line& line = lines_[next_];
    bool done = false;
    try {
      done = execute(host, line, now);
    } catch (const std::exception& e) {
      error_ = path_ + ": line " + std::to_string(line.number) + ": " + e.what();
    }
    if (!error_.empty()) {
      logMessage(host.state(), LogEntry::Level::Error, error_);
      next_ = lines_.size();
      waiting_ = false;
      return;
    }
    if (!done) return;  // waiting: the UI draws a frame and we come back
    ++next_;
    waiting_ = false;
    // A load takes seconds on a big mesh: `now` is stale after it, so the
    // next command (often a wait) starts in the next frame.
    if (line.words[0] == "load") return;
  }
}

bool EditorScript::execute(ScriptHost& host, const Line& line, double now) {
  EditorState& s = host.state();
  const std::vector<std::string>& w = line.words;
  const std::string& c = w[0];
  if (!waiting_) waitStart_ = now;
  const double waited = now - waitStart_;
  auto needArgs = [&](size_t n) {
    if (w.size() < n + 1) throw InputError(c + ": needs " + std::to_string(n) + " argument(s)");
  };
  if (c == "load") needArgs(1), host.open(w[1]);
  else if (c == "set") needArgs(2), setOption(s, w[1], w[2]);
  else if (c == "brush") {
    needArgs(1);
    s.brush.mode = w[1] == "no-seam" ? BrushMode::NoSeam : w[1] == "no-deform" ? BrushMode::NoDeform : BrushMode::Off;
  } else if (c == "radius") {
    needArgs(1);
    if (s.mesh) s.brush.radius = std::stod(w[1]) * boundingBoxDiagonal(s.mesh->loaded.mesh);
  } else if (c == "view") needArgs(1), s.requests.standardView = w[1];
  else if (c == "stroke" || c == "erase_stroke") {
    needArgs(4);
    const int steps = static_cast<int>(number(w, 5, 16));
    const Eigen::Vector2i size = host.windowSize();
    std::vector<Eigen::Vector2d> pixels;
    for (int k = 0; k <= steps; ++k) {
      const double t = double(k) / steps;
      pixels.emplace_back(((1 - t) * std::stod(w[1]) + t * std::stod(w[3])) * size.x(),
                          ((1 - t) * std::stod(w[2]) + t * std::stod(w[4])) * size.y());
    }
    host.stroke(pixels, c == "erase_stroke");
  } else if (c == "stroke_across_seam") {
    // Aim first, paint 0.3 s later: a user stops the camera before painting,
    // so the stroke does not share its frames with a camera move.
    if (!waiting_) {
      const std::string problem = aimAcrossSeam(host, number(w, 1, 4.0), seamPath_);
      if (!problem.empty()) throw InputError(problem);
      waiting_ = true;
      return false;
    }
    if (waited < 0.3) return false;
    std::vector<Eigen::Vector2d> pixels;
    for (const Vec3& p : seamPath_) pixels.push_back(toPixels(s.camera, p, host.windowSize()));
    host.stroke(pixels, false);
  } else if (c == "undo") undoEdit(s);
  else if (c == "redo") redoEdit(s);
  else if (c == "run") s.requests.run = true;
  else if (c == "stop") s.requests.stop = true;
  else if (c == "restart") s.requests.restart = true;
  else if (c == "deform") s.requests.deform = true;
  else if (c == "pieces") s.requests.makePieces = true;
  else if (c == "wait") {
    waiting_ = true;
    return waited >= number(w, 1, 1.0);
  } else if (c == "orbit") {
    // A steady drag: the camera turns a little every frame, as under the mouse.
    needArgs(2);
    const double degrees = std::stod(w[1]), seconds = std::max(std::stod(w[2]), 1e-3);
    if (!waiting_) orbited_ = 0.0;
    waiting_ = true;
    const double turn = degrees * std::min(waited / seconds, 1.0);
    s.camera.turn((turn - orbited_) * 3.14159265358979 / 180.0, 0.0);
    orbited_ = turn;
    return waited >= seconds;
  } else if (c == "wait_pieces") {
    waiting_ = true;
    if (waited > number(w, 1, 600.0)) throw InputError(c + ": timed out");
    const Snapshot* snap = s.snapshot.get();
    return snap && snap->pieces && !snap->piecesStale && host.workerIdle() && !s.requests.makePieces && waited > 0.2;
  } else if (c == "wait_sets" || c == "wait_converged") {
    waiting_ = true;
    if (waited > number(w, 1, 600.0)) throw InputError(c + ": timed out");
    const Snapshot* snap = s.snapshot.get();
    if (c == "wait_sets") return snap && snap->setsReady;
    // Converged for the constraints the UI holds now, and nothing pending.
    return snap && snap->converged && snap->constraintsVersion == s.constraintsVersion && !s.requests.constraintsChanged &&
           !s.requests.optionsChanged && host.workerIdle() && waited > 0.2;
  } else if (c == "save") needArgs(1), s.requests.saveSession = w[1];
  else if (c == "export") needArgs(1), s.requests.exportDir = w[1];
  else if (c == "quit") s.requests.quit = true;
  return true;
}

}  // namespace parting
