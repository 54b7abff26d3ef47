// The pieces of --process print (Sec 8.5, "we triangulate the base planes"):
// each part closed into a solid a slicer takes, placed on the build plate.
//   - Clipped: when the input is a closed solid free of self-intersections,
//     the input cut at the best plane of each of the part's seam loops (near
//     the seam, or by the whole half-space; the valid piece needing less
//     support wins), keeping the component the part lies in: flat bases on
//     which neighbours meet.
//   - Capped: otherwise, or where clipping is refused, each boundary loop is
//     closed by a cap (CDT in the loop's plane, interior points lifted; or in
//     the plane normal to the direction; or a fan).
//   - Placed along whichever of the part's direction, its caps' normals and
//     its flat regions' normals needs the least support (printSupport), then
//     rests on the most area.
#pragma once

#include "core/fabrication_frame.h"
#include "core/mesh.h"
#include "core/print.h"
#include "core/progress.h"
#include "core/solid_check.h"

#include <string>
#include <vector>

namespace parting {

struct PrintPiece {
  FabricationFrame frame;   ///< print frame: z = the build direction, origin so the part rests on z = 0
  TriMesh solid;            ///< the closed part in the PRINT frame, rounded to float as STL stores it
  SolidReport solidCheck;   ///< of `solid`
  SupportReport support;    ///< of `solid` along +z
  Vec3 direction = Vec3::UnitZ();  ///< its label's direction (input frame)
  std::string method = "capped";  ///< "clipped near the seams" / "clipped by the seam planes" (the input cut
                                  ///< by its seams' planes) or "capped" (its loops closed)
  std::string standsOn = "direction";  ///< how it is placed: "direction" (its label's d up), "cap" (on one of
                                       ///< its caps) or "flat region" (on a flat region of its own surface)
  int overhangFaces = 0;    ///< faces of the part surface that break Eq. 17 along `direction` (merged small parts)
  int caps = 0;             ///< boundary loops closed
  int earsRemoved = 0;      ///< part faces with two boundary edges left out with their cap (see print.cpp)
  double capArea = 0.0;     ///< area of the caps
  double capFlatness = 0.0; ///< largest distance of a cap's loop from its plane, model units (0 = planar)
  std::string problem;      ///< why a cap could not be made well (a fan was used), empty when fine
};

struct PrintResult {
  PrintSettings settings;
  std::vector<PrintPiece> pieces;  ///< one per part, in part order
  double supportArea() const;
  bool supportFree() const;        ///< every piece prints without support
  bool allSolid() const;           ///< every piece passed the solid check
};

/// Closes and orients every part (input coordinates; parts[i] goes along
/// directions[i]); pieces in part order. `whole` is the input the parts
/// partition: when it is a closed solid free of self-intersections, a piece is
/// the input clipped by its seams' planes (exactly flat bases, neighbours
/// meeting on them), else, or where that fails, the part closed by caps on
/// its loops. Cancellable through `progress`.
PrintResult printParts(const std::vector<TriMesh>& parts, const std::vector<Vec3>& directions,
                       const PrintSettings& settings, const TriMesh& whole, const Progress& progress = {});

}  // namespace parting
