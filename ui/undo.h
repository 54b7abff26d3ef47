// Undo/redo for the editor: brush strokes (which faces changed in which
// mask) and parameter changes (the whole PipelineOptions before and after).
// Plain data; ui/editor_state.h applies the entries.
#pragma once

#include "core/pipeline.h"

#include <cstdint>
#include <string>
#include <variant>
#include <vector>

namespace parting {

/// Which painted mask a stroke edits (Sec 5.3).
enum class MaskKind { NoSeam, NoDeform };

struct StrokeEdit {
  MaskKind mask = MaskKind::NoSeam;
  std::vector<int> faces;          ///< faces whose value changed, in the order they were painted
  std::vector<uint8_t> before;     ///< their previous values
  uint8_t after = 1;               ///< the value the stroke wrote (1 = paint, 0 = erase)
};

struct OptionsEdit {
  PipelineOptions before, after;
  std::string what;                ///< e.g. "lambda", for the log
};

using Edit = std::variant<StrokeEdit, OptionsEdit>;

/// Linear history: a new edit drops everything that was undone.
class UndoStack {
 public:
  /// Records an edit that has already been applied.
  void push(Edit edit);
  bool canUndo() const { return position_ > 0; }
  bool canRedo() const { return position_ < history_.size(); }
  /// The edit to revert (moves the cursor back); call only if canUndo().
  const Edit& undo();
  /// The edit to re-apply (moves the cursor forward); call only if canRedo().
  const Edit& redo();
  size_t size() const { return history_.size(); }
  size_t position() const { return position_; }
  void clear();

  static constexpr size_t kMaxEntries = 200;  ///< oldest entries are dropped beyond this

 private:
  std::vector<Edit> history_;
  size_t position_ = 0;
};

}  // namespace parting
