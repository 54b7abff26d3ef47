// Bridges the editor state and core/session.h: loading a mesh or a session
// into an EditorState, and turning the state back into a Session. The view
// part of the session (camera, view settings, selection, brush) is defined
// here, since core does not know the renderer's types.
#pragma once

#include "core/session.h"
#include "ui/editor_state.h"

#include <memory>
#include <string>

namespace parting {

/// Loads and prepares a mesh; "" or "<default>" = the built-in default model. Throws InputError.
std::shared_ptr<const PreparedMesh> loadPreparedMesh(const std::string& path);

/// Opens a mesh or a session file (chosen by isSessionFile) into `state`.
/// A session restores options, masks, the labeling (as a Snapshot, so the
/// parts show at once) and the view exactly. Throws InputError.
void openDocument(EditorState& state, const std::string& path);

/// The session for the current state; the mesh path is stored relative to
/// the session file's directory when `sessionPath` is given.
Session sessionFromState(const EditorState& state, const std::string& sessionPath);

nlohmann::json viewToJson(const EditorState& state);
void viewFromJson(const nlohmann::json& j, EditorState& state);

}  // namespace parting
