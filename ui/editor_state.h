// The editor's whole UI state in one plain struct, passed explicitly to the
// panel, the brush and the scene sync (no globals). The app owns it, feeds it
// the worker's snapshots, and consumes the requests the panel raises.
#pragma once

#include "core/constraints.h"
#include "core/picking.h"
#include "core/pipeline.h"
#include "render/camera.h"
#include "render/scene.h"
#include "ui/snapshot.h"
#include "ui/undo.h"

#include <memory>
#include <string>
#include <vector>

namespace parting {

enum class BrushMode { Off, NoSeam, NoDeform };

struct BrushSettings {
  BrushMode mode = BrushMode::Off;  ///< which mask the left mouse button paints
  double radius = 0.0;              ///< world (input) units; 0 = 3% of the diagonal, set on load
};

/// Actions the panel or a shortcut asks for; the app performs and clears them.
struct EditorRequests {
  bool run = false;            ///< start or continue the optimization
  bool stop = false;           ///< pause the worker
  bool restart = false;        ///< new random labeling, then run
  bool deform = false;         ///< deform + remesh the current labeling
  bool makePieces = false;     ///< make the process's solids (and keep them up to date), show them
  bool stopPieces = false;     ///< the pieces are hidden: stop keeping them up to date
  bool optionsChanged = false; ///< options edited: the worker re-plans what to recompute
  bool constraintsChanged = false;
  bool fitView = false;
  bool quit = false;
  std::string openMesh, openSession, saveSession, exportDir;  ///< non-empty = do it
  std::string standardView;    ///< "+x" ... "iso", "part" = along the selected part's direction
  std::vector<int> frameFaces; ///< non-empty: frame these faces
};

/// Rolling frame-time statistics of the UI thread.
struct FrameStats {
  std::vector<float> milliseconds;  ///< recent frame times, bounded ring
  size_t next = 0;
  void add(float ms);
  float percentile(double p) const;
  float last() const;
};

struct EditorState {
  // The document.
  std::string meshPath;                          ///< "" = built-in model
  std::string sessionPath;                       ///< last session opened or saved
  std::shared_ptr<const PreparedMesh> mesh;      ///< null until a mesh is loaded
  uint64_t meshVersion = 0;                      ///< newVersion() at every load
  PipelineOptions options;                       ///< what the panel edits and the worker runs
  UserConstraints constraints;                   ///< painted masks, sized #F
  uint64_t constraintsVersion = 0;               ///< newVersion() at every change

  // Results.
  std::shared_ptr<const Snapshot> snapshot;      ///< latest worker publication (or a restored session)

  // View and tools.
  Camera camera;
  ViewSettings view;
  BrushSettings brush;
  int selectedPart = -1;
  std::vector<int> framedFaces;                  ///< highlighted by a warning's "frame" button
  uint64_t framedVersion = 0;

  UndoStack undo;
  std::vector<LogEntry> log;
  uint64_t lastWorkerMessage = 0;                ///< sequence number of the newest worker message copied into `log`
  EditorRequests requests;
  FrameStats frames;

  // Panel text fields and windows.
  std::string meshPathInput, sessionPathInput = "session.json", exportPathInput = "parting-out";
  PipelineOptions optionsAtActivation;           ///< options when the widget being edited was activated (undo "before")
  bool showHelp = false;
  bool showPanel = true;
};

/// Appends to the log (bounded to the last 500 entries).
void logMessage(EditorState& state, LogEntry::Level level, const std::string& text, std::vector<int> faces = {});

/// Sets the mesh: resets constraints, labeling, undo history, brush radius and the view.
void setMesh(EditorState& state, std::shared_ptr<const PreparedMesh> mesh, const std::string& path);

/// Applies a recorded edit in reverse (undo) or forward (redo) and raises the matching request.
void undoEdit(EditorState& state);
void redoEdit(EditorState& state);

/// Records a parameter change (the options already hold `after`) and asks the worker to re-plan.
void commitOptionsChange(EditorState& state, const PipelineOptions& before, const std::string& what);

/// Frames `faces` (or everything when empty): camera target and distance.
void frameFaces(EditorState& state, const std::vector<int>& faces);

/// Keeps a Scene in step with the state, re-packing per-face data only when
/// the labeling, masks, framing or mesh changed (the renderer's dirty flags).
class SceneSync {
 public:
  void update(const EditorState& state, Scene& scene);

 private:
  const PreparedMesh* mesh_ = nullptr;
  uint64_t meshVersion_ = 0, generation_ = ~0ull, constraintsVersion_ = ~0ull, framedVersion_ = ~0ull;
  const DeformedResult* deformed_ = nullptr;
  const DisplayParts* parts_ = nullptr;
  const PiecesDisplay* pieces_ = nullptr;
};

}  // namespace parting
