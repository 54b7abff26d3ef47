// `parting check` on the outputs of --process print (core/print_output.h),
// from the files alone: each part surface keeps Eq. 17 along its direction
// (the "C1" column: no face overhangs by more than the angle, except faces
// resting on the plate), each print piece is a valid solid
// (core/solid_check.h), and the support it needs, measured again on the
// written piece, is what result.json states. A piece that needs support
// passes when result.json says so: the check verifies that the user is told
// the truth, the CLI and the summary say what needs support.
#pragma once

#include "core/check.h"
#include "core/print.h"

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace parting {

/// The print settings result.json's "print" object records; nullopt if malformed.
std::optional<PrintSettings> readPrintSettings(const nlohmann::json& summary);

/// Eq. 17 on a part surface (input coordinates) along `direction`; named
/// "C1". Passes when the faces that overhang are exactly as many as
/// result.json's parts[i].print.overhang_faces (small parts merged in,
/// core/print.h mergeSmallParts), zero otherwise.
CheckItem checkPrintSurface(const TriMesh& part, const Vec3& direction, const PrintSettings& settings,
                            int claimedOverhangFaces);

/// The items "solid" and "support" of one part's piece; `entry` is result.json's parts[i].
/// `solid`, if given, receives the piece as read from its STL (left empty when unreadable).
std::vector<CheckItem> checkPrintPiece(const nlohmann::json& entry, const PrintSettings& settings,
                                       const std::string& dir, TriMesh* solid = nullptr);

/// The global item "plate": print.3mf (result.json's print.plate.file), read
/// with lib3mf, holds one build item per part, named "part NN", carrying
/// exactly the triangles of print_NN.stl (the same corners in the same order,
/// bitwise; so it is the solid the part rows check), placed resting on z = 0
/// with no two pieces' footprints overlapping. `solids[i]` is print_NN.stl of
/// part i as checkPrintPiece read it (empty when unreadable).
CheckItem checkPrintPlate(const nlohmann::json& result, const std::string& dir, const std::vector<TriMesh>& solids);

}  // namespace parting
