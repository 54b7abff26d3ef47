// What a run fabricates (issue #5): the height-field parts alone, or a
// process-specific set of outputs built from them. The segmentation (Sec 4-6)
// is the same for every process; only the outputs of the last stage differ.
#pragma once

#include <optional>
#include <string>

namespace parting {

/// The fabrication process of `parting segment --process`. New processes
/// are added here and in processName/parseProcess.
enum class Process {
  Surface,  ///< the parts as surfaces only (part_NN.obj/.stl)
  Mill,     ///< 3-axis milling (Sec 8.2): stock solids, height maps, G-code, unreachable regions
  Mold,     ///< multi-piece casting (Sec 8.1): a mold piece per part, pour spout, removal analysis; the default
  Print,    ///< support-free 3D printing (Sec 8.5): Eq. 17/18 segmentation, closed print pieces, support report
};

/// The length unit the user says the model is in (`--units`). parting never
/// scales anything by it: it is a label written into every output so that a
/// viewer, a slicer or a CNC controller reads the numbers as what they are.
enum class LengthUnit {
  Model,       ///< "model": unknown / whatever the input file uses
  Millimetre,  ///< "mm"
};

/// "surface", "mill", "mold", "print".
const char* processName(Process p);
/// The inverse of processName; nullopt for an unknown name.
std::optional<Process> parseProcess(const std::string& name);
/// "model", "mm".
const char* unitName(LengthUnit u);
/// Accepts "model", "model-units" and "mm"; nullopt otherwise.
std::optional<LengthUnit> parseUnit(const std::string& name);

}  // namespace parting
