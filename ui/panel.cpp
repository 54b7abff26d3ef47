#include "ui/panel.h"

#include "ui/pieces_display.h"

#include <imgui.h>
#include <imgui_stdlib.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace parting {
namespace {

void fileSection(EditorState& s) {
  if (!ImGui::CollapsingHeader("File", ImGuiTreeNodeFlags_DefaultOpen)) return;
  ImGui::InputText("mesh##path", &s.meshPathInput);
  ImGui::SameLine();
  if (ImGui::Button("Open mesh")) s.requests.openMesh = s.meshPathInput.empty() ? "<default>" : s.meshPathInput;
  ImGui::InputText("session##path", &s.sessionPathInput);
  if (ImGui::Button("Open session")) s.requests.openSession = s.sessionPathInput;
  ImGui::SameLine();
  if (ImGui::Button("Save session")) s.requests.saveSession = s.sessionPathInput;
  ImGui::InputText("output dir", &s.exportPathInput);
  ImGui::SameLine();
  if (ImGui::Button("Export")) s.requests.exportDir = s.exportPathInput;
}

/// Records undo + re-plan when the last widget finished an edit.
void trackEdit(EditorState& s, const char* what) {
  if (ImGui::IsItemActivated()) s.optionsAtActivation = s.options;
  if (ImGui::IsItemDeactivatedAfterEdit()) commitOptionsChange(s, s.optionsAtActivation, what);
}

void processSection(EditorState& s);

void parameterSection(EditorState& s) {
  if (!ImGui::CollapsingHeader("Parameters", ImGuiTreeNodeFlags_DefaultOpen)) return;
  PipelineOptions& o = s.options;
  ImGui::InputDouble("gamma (Sec 4.1)", &o.gamma, 0.005, 0.05, "%.4f");
  trackEdit(s, "gamma");
  ImGui::InputDouble("lambda (Eq. 5)", &o.lambda, 10.0, 100.0, "%.1f");
  trackEdit(s, "lambda");
  ImGui::InputInt("directions", &o.directions, 10, 100);
  trackEdit(s, "directions");
  ImGui::InputInt("restarts", &o.restarts);
  trackEdit(s, "restarts");
  ImGui::InputScalar("seed", ImGuiDataType_U64, &o.seed);
  trackEdit(s, "seed");
  ImGui::Checkbox("shell constraint (C3)", &o.shell);
  trackEdit(s, "shell");
  bool volume = o.buildVolume.has_value();
  if (ImGui::Checkbox("build volume (C4)", &volume)) {
    const PipelineOptions before = o;
    if (volume) o.buildVolume = Vec3(100, 100, 100);
    else o.buildVolume.reset();
    commitOptionsChange(s, before, "build volume");
  }
  if (o.buildVolume) {
    double* xyz = o.buildVolume->data();
    ImGui::InputScalarN("X Y Z", ImGuiDataType_Double, xyz, 3, nullptr, nullptr, "%.1f");
    trackEdit(s, "build volume");
  }
  ImGui::InputInt("ARAP iterations", &o.arapIterations);
  trackEdit(s, "ARAP iterations");
  // absorbSmallParts: 0 keeps the parts exactly as segmented.
  ImGui::InputDouble("small parts (share of area)", &o.smallPartShare, 0.005, 0.05, "%.4f");
  trackEdit(s, "small parts");
  if (o.directions < 1) o.directions = 1;
  if (o.restarts < 1) o.restarts = 1;
  if (o.arapIterations < 0) o.arapIterations = 0;
  if (o.gamma < 0) o.gamma = 0;
  if (o.lambda < 0) o.lambda = 0;
  o.smallPartShare = std::isfinite(o.smallPartShare) ? std::clamp(o.smallPartShare, 0.0, 1.0) : 0.0;
  processSection(s);
}

// Issue #5: the process the export fabricates. Mold, mill and surface share
// one segmentation, so switching among them re-plans nothing; print has its
// own (Eq. 17/18), so switching to or from it, or its overhang angle,
// recomputes the candidate sets. Lengths are model units; 0 in a length field
// means the default rule of core/mill.h / core/mold.h / core/print.h.
void processSection(EditorState& s) {
  PipelineOptions& o = s.options;
  const PipelineOptions before = o;
  // Combo order; the index is the position in this list.
  const Process order[] = {Process::Mold, Process::Mill, Process::Print, Process::Surface};
  const char* processes[] = {"mold (multi-piece)", "mill (3-axis)", "print (support-free)", "surface (parts only)"};
  int process = static_cast<int>(std::find(std::begin(order), std::end(order), o.process) - std::begin(order));
  if (ImGui::Combo("process", &process, processes, 4)) {
    o.process = order[process];
    commitOptionsChange(s, before, "process");
  }
  int unit = o.units == LengthUnit::Millimetre ? 1 : 0;
  const char* units[] = {"model units", "mm"};
  if (ImGui::Combo("units", &unit, units, 2)) {
    o.units = unit == 1 ? LengthUnit::Millimetre : LengthUnit::Model;
    commitOptionsChange(s, before, "units");
  }
  const auto length = [&](const char* label, std::optional<double>& value) {
    double v = value.value_or(0.0);
    ImGui::InputDouble(label, &v, 0.0, 0.0, "%.4g");
    value = v > 0.0 && std::isfinite(v) ? std::optional<double>(v) : std::nullopt;
    trackEdit(s, label);
  };
  if (o.process == Process::Mold) {
    length("wall (0 = auto)", o.mold.wall);
    if (ImGui::Checkbox("pour spout", &o.mold.spout)) commitOptionsChange(s, before, "pour spout");
    if (o.mold.spout) length("spout radius (0 = auto)", o.mold.spoutRadius);
    if (ImGui::Checkbox("vents at air pockets", &o.mold.vents)) commitOptionsChange(s, before, "vents");
    if (o.mold.vents) length("vent radius (0 = auto)", o.mold.ventRadius);
    if (ImGui::Checkbox("registration keys", &o.mold.keys)) commitOptionsChange(s, before, "registration keys");
    if (o.mold.keys) length("key radius (0 = auto)", o.mold.keyRadius);
    length("clearance (0 = auto)", o.mold.clearance);
    return;
  }
  if (o.process == Process::Print) {
    float angle = static_cast<float>(o.print.overhangAngle);
    if (ImGui::SliderFloat("overhang angle", &angle, 0.0f, 89.0f, "%.0f deg")) o.print.overhangAngle = angle;
    trackEdit(s, "overhang angle");
    length("base tolerance (0 = auto)", o.print.baseTolerance);
    return;
  }
  if (o.process != Process::Mill) return;
  length("tool radius (0 = auto)", o.mill.toolRadius);
  length("stepover (0 = auto)", o.mill.stepover);
  ImGui::InputDouble("feed (per min)", &o.mill.feed, 0.0, 0.0, "%.4g");
  trackEdit(s, "feed");
  if (!(o.mill.feed > 0.0) || !std::isfinite(o.mill.feed)) o.mill.feed = 1000.0;
  if (o.mill.toolRadius && o.mill.stepover && *o.mill.stepover > 2.0 * *o.mill.toolRadius)
    o.mill.stepover = 2.0 * *o.mill.toolRadius;
}

void runSection(EditorState& s) {
  if (!ImGui::CollapsingHeader("Run", ImGuiTreeNodeFlags_DefaultOpen)) return;
  const Snapshot* snap = s.snapshot.get();
  const bool running = snap && snap->running;
  if (running) {
    if (ImGui::Button("Stop")) s.requests.stop = true;
  } else if (ImGui::Button(snap && !snap->labels.empty() ? "Continue" : "Run")) {
    s.requests.run = true;
  }
  ImGui::SameLine();
  if (ImGui::Button("Restart")) s.requests.restart = true;
  ImGui::SameLine();
  if (ImGui::Button("Deform")) s.requests.deform = true;
  ImGui::SameLine();
  ImGui::BeginDisabled(s.options.process == Process::Surface);
  if (ImGui::Button("Pieces")) s.requests.makePieces = true;
  if (ImGui::IsItemHovered(ImGuiHoveredFlags_AllowWhenDisabled))
    ImGui::SetTooltip("make the %s solids and keep them up to date (O shows / hides them)",
                      processName(s.options.process));
  ImGui::EndDisabled();
  if (snap) {
    char overlay[96];
    std::snprintf(overlay, sizeof overlay, "%s %.0f%%", snap->stage.c_str(), 100.0 * snap->progress);
    ImGui::ProgressBar(static_cast<float>(snap->progress), ImVec2(-1, 0), overlay);
  }
}

void statisticsSection(EditorState& s) {
  if (!ImGui::CollapsingHeader("Statistics", ImGuiTreeNodeFlags_DefaultOpen)) return;
  if (s.mesh) {
    ImGui::Text("faces %d  vertices %d", s.mesh->loaded.mesh.numFaces(), s.mesh->loaded.mesh.numVertices());
  }
  if (const Snapshot* snap = s.snapshot.get()) {
    if (snap->parts) ImGui::Text("parts %zu", snap->parts->faceCounts.size());
    if (snap->setsReady) {
      ImGui::Text("candidate sets %d  expansions %lld", snap->setCount, static_cast<long long>(snap->expansions));
      ImGui::Text("energy: seam %.4f  labels %.1f  hard %lld", snap->energy.seam, snap->energy.labelCost,
                  static_cast<long long>(snap->energy.hard));
      ImGui::Text("last stage %.2f s", snap->stageSeconds);
    } else if (!snap->labels.empty()) {
      // A reopened session: its labeling shows before the sets are recomputed.
      ImGui::TextDisabled("labeling from the session; Run recomputes the sets");
    }
    if (snap->converged) ImGui::TextColored(ImVec4(0.5f, 1, 0.5f, 1), "converged");
    if (snap->deformed) {
      ImGui::Text("ARAP residual %.4g  violating %d -> %d  remeshed %d", snap->deformed->arapResidual,
                  snap->deformed->violatingBefore, snap->deformed->violatingAfterArap, snap->deformed->remeshedFaces);
    }
  }
  ImGui::Text("frame %.1f ms (p99 %.1f ms)", s.frames.last(), s.frames.percentile(0.99));
}

/// One row of the part list; clicking it selects (or deselects) the part.
void partRow(EditorState& s, const DisplayParts& parts, size_t p) {
  ImGui::TableNextRow();
  ImGui::TableNextColumn();
  const Eigen::Vector3f c = partColor(static_cast<int>(p));
  ImGui::ColorButton("##c", ImVec4(c.x(), c.y(), c.z(), 1), ImGuiColorEditFlags_NoTooltip, ImVec2(12, 12));
  ImGui::SameLine();
  char label[32];
  std::snprintf(label, sizeof label, "%zu", p);
  if (ImGui::Selectable(label, s.selectedPart == static_cast<int>(p), ImGuiSelectableFlags_SpanAllColumns)) {
    s.selectedPart = s.selectedPart == static_cast<int>(p) ? -1 : static_cast<int>(p);
  }
  ImGui::TableNextColumn();
  ImGui::Text("%d", parts.faceCounts[p]);
  ImGui::TableNextColumn();
  ImGui::Text("%.4g", parts.areas[p]);
  ImGui::TableNextColumn();
  ImGui::Text("%d", parts.violating[p]);
  ImGui::TableNextColumn();
  const Vec3& d = parts.directions[p];
  ImGui::Text("%+.2f %+.2f %+.2f", d.x(), d.y(), d.z());  // unit fabrication direction
}

void partSection(EditorState& s) {
  const Snapshot* snap = s.snapshot.get();
  if (!snap || !snap->parts || !ImGui::CollapsingHeader("Parts", ImGuiTreeNodeFlags_DefaultOpen)) return;
  const DisplayParts& parts = *snap->parts;
  if (!ImGui::BeginTable("parts", 5, ImGuiTableFlags_RowBg | ImGuiTableFlags_ScrollY | ImGuiTableFlags_SizingFixedFit,
                         ImVec2(0, 160))) return;
  ImGui::TableSetupColumn("part");
  ImGui::TableSetupColumn("faces");
  ImGui::TableSetupColumn("area");
  ImGui::TableSetupColumn("C1 viol.");
  ImGui::TableSetupColumn("direction");
  ImGui::TableHeadersRow();
  // Only the visible rows are built: a random start labeling has thousands of parts.
  ImGuiListClipper clipper;
  clipper.Begin(static_cast<int>(parts.faceCounts.size()));
  while (clipper.Step()) {
    for (size_t p = size_t(clipper.DisplayStart); p < size_t(clipper.DisplayEnd); ++p) partRow(s, parts, p);
  }
  ImGui::EndTable();
}

/// Issue #5: what the process made of the parts, in the CLI's words, with the
/// lines that need the user's attention in red (their pieces are red in the view).
void piecesSection(EditorState& s) {
  const Snapshot* snap = s.snapshot.get();
  if (!snap || !snap->pieces || !ImGui::CollapsingHeader("Pieces", ImGuiTreeNodeFlags_DefaultOpen)) return;
  const PiecesDisplay& pieces = *snap->pieces;
  if (snap->piecesStale) ImGui::TextColored(ImVec4(1, 0.85f, 0.3f, 1), "out of date: being made again");
  ImGui::BeginChild("pieces", ImVec2(0, 120), true, ImGuiWindowFlags_HorizontalScrollbar);
  for (const SummaryLine& line : pieces.summary) {
    if (line.problem) ImGui::TextColored(ImVec4(1, 0.4f, 0.4f, 1), "%s", line.text.c_str());
    else ImGui::TextUnformatted(line.text.c_str());
  }
  ImGui::EndChild();
}

void viewSection(EditorState& s) {
  if (!ImGui::CollapsingHeader("View", ImGuiTreeNodeFlags_DefaultOpen)) return;
  ViewSettings& v = s.view;
  ImGui::Checkbox("flat", &v.flatShading);
  ImGui::SameLine();
  ImGui::Checkbox("wireframe", &v.wireframe);
  ImGui::SameLine();
  ImGui::Checkbox("seams", &v.seams);
  ImGui::Checkbox("arrows", &v.arrows);
  ImGui::SameLine();
  ImGui::Checkbox("overlays", &v.overlays);
  ImGui::SameLine();
  ImGui::Checkbox("(C1) violations", &v.violations);
  ImGui::Checkbox("heat map", &v.heatMap);
  ImGui::SameLine();
  ImGui::Checkbox("deformed", &v.showDeformed);
  ImGui::SameLine();
  ImGui::BeginDisabled(!s.snapshot || !s.snapshot->pieces);
  if (ImGui::Checkbox("pieces", &v.showPieces)) (v.showPieces ? s.requests.makePieces : s.requests.stopPieces) = true;
  ImGui::EndDisabled();
  ImGui::SliderFloat("exploded", &v.explode, 0.0f, 1.0f);
  for (const char* name : {"+x", "-x", "+y", "-y", "+z", "-z", "iso"}) {
    if (ImGui::SmallButton(name)) s.requests.standardView = name;
    ImGui::SameLine();
  }
  if (ImGui::SmallButton("part")) s.requests.standardView = "part";
  ImGui::SameLine();
  if (ImGui::SmallButton("fit")) s.requests.fitView = true;
}

void brushSection(EditorState& s) {
  if (!ImGui::CollapsingHeader("Brush", ImGuiTreeNodeFlags_DefaultOpen)) return;
  int mode = static_cast<int>(s.brush.mode);
  ImGui::RadioButton("off", &mode, 0);
  ImGui::SameLine();
  ImGui::RadioButton("no seam", &mode, 1);
  ImGui::SameLine();
  ImGui::RadioButton("no deformation", &mode, 2);
  s.brush.mode = static_cast<BrushMode>(mode);
  if (s.mesh) {
    const double diagonal = boundingBoxDiagonal(s.mesh->loaded.mesh);
    const double lo = 0.002 * diagonal, hi = 0.25 * diagonal;
    ImGui::SliderScalar("radius", ImGuiDataType_Double, &s.brush.radius, &lo, &hi, "%.3g",
                        ImGuiSliderFlags_Logarithmic);
  }
  ImGui::TextDisabled("left drag paints, Shift+drag erases");
  ImGui::BeginDisabled(!s.undo.canUndo());
  if (ImGui::Button("Undo")) undoEdit(s);
  ImGui::EndDisabled();
  ImGui::SameLine();
  ImGui::BeginDisabled(!s.undo.canRedo());
  if (ImGui::Button("Redo")) redoEdit(s);
  ImGui::EndDisabled();
}

void logSection(EditorState& s) {
  if (!ImGui::CollapsingHeader("Messages", ImGuiTreeNodeFlags_DefaultOpen)) return;
  ImGui::BeginChild("log", ImVec2(0, 150), true);
  for (size_t i = 0; i < s.log.size(); ++i) {
    const LogEntry& e = s.log[i];
    const ImVec4 color = e.level == LogEntry::Level::Error     ? ImVec4(1, 0.4f, 0.4f, 1)
                         : e.level == LogEntry::Level::Warning ? ImVec4(1, 0.85f, 0.3f, 1)
                                                               : ImVec4(0.85f, 0.85f, 0.85f, 1);
    if (!e.faces.empty()) {
      ImGui::PushID(static_cast<int>(i));
      if (ImGui::SmallButton("frame")) s.requests.frameFaces = e.faces;
      ImGui::PopID();
      ImGui::SameLine();
    }
    ImGui::PushStyleColor(ImGuiCol_Text, color);
    ImGui::TextWrapped("%s", e.text.c_str());
    ImGui::PopStyleColor();
  }
  if (ImGui::GetScrollY() >= ImGui::GetScrollMaxY()) ImGui::SetScrollHereY(1.0f);
  ImGui::EndChild();
}

}  // namespace

void drawPanel(EditorState& state, float height) {
  if (!state.showPanel) return;
  ImGui::SetNextWindowPos(ImVec2(0, 0), ImGuiCond_Always);
  ImGui::SetNextWindowSize(ImVec2(kPanelWidth, height), ImGuiCond_Always);
  ImGui::Begin("parting", nullptr, ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse);
  ImGui::PushItemWidth(-150);  // room for the labels
  fileSection(state);
  parameterSection(state);
  runSection(state);
  statisticsSection(state);
  partSection(state);
  piecesSection(state);
  viewSection(state);
  brushSection(state);
  logSection(state);
  if (ImGui::Button("Help (H)")) state.showHelp = !state.showHelp;
  ImGui::PopItemWidth();
  ImGui::End();
}

void drawHelpWindow(EditorState& state) {
  if (!state.showHelp) return;
  ImGui::SetNextWindowSize(ImVec2(420, 0), ImGuiCond_FirstUseEver);
  ImGui::Begin("Keyboard shortcuts", &state.showHelp);
  if (ImGui::BeginTable("keys", 2)) {
    for (const Shortcut& k : shortcuts()) {
      ImGui::TableNextRow();
      ImGui::TableNextColumn();
      ImGui::TextUnformatted(k.keys);
      ImGui::TableNextColumn();
      ImGui::TextUnformatted(k.description);
    }
    ImGui::EndTable();
  }
  ImGui::TextWrapped("Mouse: left drag orbits (paints in brush mode), right or middle drag pans, wheel zooms.");
  ImGui::End();
}

void drawLegendLabels(const EditorState& state, float x0, float width, float height) {
  const Snapshot* snap = state.snapshot.get();
  if (!state.view.heatMap || !snap) return;
  // The pieces view's heat map is the mill's unreachable depth; otherwise the deformation's displacement.
  const bool pieces = state.view.showPieces && snap->pieces;
  if (!pieces && !snap->deformed) return;
  float maxValue = state.view.heatMax;
  if (maxValue <= 0 && pieces) {
    for (const float d : snap->pieces->vertexScalar) maxValue = std::max(maxValue, d);
  } else if (maxValue <= 0) {
    for (const Vec3& d : snap->deformed->vertexDisplacement) maxValue = std::max(maxValue, float(d.norm()));
  }
  // The bar spans NDC x 0.86..0.92, y -0.7..0.7 (render/renderer.cpp).
  ImDrawList* draw = ImGui::GetForegroundDrawList();
  char text[32];
  std::snprintf(text, sizeof text, "%.3g", maxValue);
  draw->AddText(ImVec2(x0 + width * 0.965f - 40, height * 0.15f - 7), IM_COL32_WHITE, text);
  draw->AddText(ImVec2(x0 + width * 0.965f - 40, height * 0.85f - 7), IM_COL32_WHITE, "0");
  draw->AddText(ImVec2(x0 + width * 0.93f - 100, height * 0.10f), IM_COL32_WHITE,
                pieces ? "unreachable depth" : "displacement");
}

const std::vector<Shortcut>& shortcuts() {
  static const std::vector<Shortcut> table = {
      {' ', false, false, "Space", "run / stop the optimization"},
      {'R', false, false, "R", "restart from a new random labeling"},
      {'D', false, false, "D", "deform and remesh the current labeling"},
      {'F', false, false, "F", "fit the view"},
      {'1', false, false, "1..6", "view from +x, -x, +y, -y, +z, -z"},
      {'0', false, false, "0", "oblique view"},
      {'P', false, false, "P", "view along the selected part's direction"},
      {'B', false, false, "B", "brush: off -> no seam -> no deformation"},
      {'[', false, false, "[ / ]", "brush radius smaller / larger"},
      {'W', false, false, "W", "wireframe"},
      {'S', false, false, "S", "seams"},
      {'A', false, false, "A", "direction arrows"},
      {'M', false, false, "M", "heat map: displacement; mill unreachable depth on pieces"},
      {'T', false, false, "T", "original / deformed"},
      {'E', false, false, "E", "exploded view on / off"},
      {'O', false, false, "O", "the process's pieces on / off (made on first use)"},
      {'L', false, false, "L", "flat / smooth shading"},
      {'Z', true, false, "Ctrl+Z", "undo"},
      {'Y', true, false, "Ctrl+Y, Ctrl+Shift+Z", "redo"},
      {'S', true, false, "Ctrl+S", "save the session"},
      {'\t', false, false, "Tab", "show / hide the panel"},
      {27, false, false, "Esc", "deselect the part"},
      {'H', false, false, "H", "this help"},
  };
  return table;
}

bool applyShortcut(EditorState& s, int key, bool ctrl, bool shift) {
  ViewSettings& v = s.view;
  if (ctrl) {
    if (key == 'Z' && !shift) undoEdit(s);
    else if (key == 'Y' || (key == 'Z' && shift)) redoEdit(s);
    else if (key == 'S') s.requests.saveSession = s.sessionPathInput;
    else return false;
    return true;
  }
  static const char* const views[] = {"+x", "-x", "+y", "-y", "+z", "-z"};
  switch (key) {
    case ' ': (s.snapshot && s.snapshot->running ? s.requests.stop : s.requests.run) = true; break;
    case 'R': s.requests.restart = true; break;
    case 'D': s.requests.deform = true; break;
    case 'F': s.requests.fitView = true; break;
    case '0': s.requests.standardView = "iso"; break;
    case 'P': s.requests.standardView = "part"; break;
    case 'B': s.brush.mode = static_cast<BrushMode>((static_cast<int>(s.brush.mode) + 1) % 3); break;
    case '[': s.brush.radius /= 1.25; break;
    case ']': s.brush.radius *= 1.25; break;
    case 'W': v.wireframe = !v.wireframe; break;
    case 'S': v.seams = !v.seams; break;
    case 'A': v.arrows = !v.arrows; break;
    case 'M': v.heatMap = !v.heatMap; break;
    case 'T': v.showDeformed = !v.showDeformed; break;
    case 'E': v.explode = v.explode > 0 ? 0.0f : 0.4f; break;
    case 'O':
      v.showPieces = !v.showPieces;
      (v.showPieces ? s.requests.makePieces : s.requests.stopPieces) = true;
      break;
    case 'L': v.flatShading = !v.flatShading; break;
    case '\t': s.showPanel = !s.showPanel; break;
    case 27: s.selectedPart = -1; break;
    case 'H': s.showHelp = !s.showHelp; break;
    default:
      if (key >= '1' && key <= '6') {
        s.requests.standardView = views[key - '1'];
        break;
      }
      return false;
  }
  return true;
}

}  // namespace parting
