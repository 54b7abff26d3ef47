// The built-in default model: a procedural "sculpture" made by parting itself
// (files from ../shared may not ship), so that `parting` with no arguments has
// something meaningful to work on. It is a closed, genus-1 surface: a thick
// rippled body whose ribs overhang in every direction, joined to a thin handle
// — a shape no single height field covers, needing a few parts.
#pragma once

#include "core/mesh.h"

namespace parting {

struct DefaultModelOptions {
  int segmentsAround = 160;  ///< samples along the ring (body + handle)
  int segmentsTube = 64;     ///< samples around the tube
};

/// The default sculpture in model units (about 120 x 100 x 50, "millimetres").
TriMesh makeDefaultModel(const DefaultModelOptions& options = {});

}  // namespace parting
