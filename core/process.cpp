#include "core/process.h"

namespace parting {

const char* processName(Process p) {
  switch (p) {
    case Process::Surface: return "surface";
    case Process::Mill: return "mill";
    case Process::Mold: return "mold";
    case Process::Print: return "print";
  }
  return "surface";
}

std::optional<Process> parseProcess(const std::string& name) {
  if (name == "surface") return Process::Surface;
  if (name == "mill") return Process::Mill;
  if (name == "mold") return Process::Mold;
  if (name == "print") return Process::Print;
  return std::nullopt;
}

const char* unitName(LengthUnit u) { return u == LengthUnit::Millimetre ? "mm" : "model"; }

std::optional<LengthUnit> parseUnit(const std::string& name) {
  if (name == "mm") return LengthUnit::Millimetre;
  if (name == "model" || name == "model-units") return LengthUnit::Model;
  return std::nullopt;
}

}  // namespace parting
