#include "ui/undo.h"

namespace parting {

void UndoStack::push(Edit edit) {
  history_.resize(position_);
  history_.push_back(std::move(edit));
  if (history_.size() > kMaxEntries) history_.erase(history_.begin());
  position_ = history_.size();
}

const Edit& UndoStack::undo() { return history_[--position_]; }

const Edit& UndoStack::redo() { return history_[position_++]; }

void UndoStack::clear() {
  history_.clear();
  position_ = 0;
}

}  // namespace parting
