#include "app/commands.h"
#include "core/check.h"
#include "core/default_model.h"
#include "core/mesh_io.h"

#include <cstdio>

namespace parting::app {

int runCheck(const CheckArgs& args) {
  try {
    const CheckReport report = checkOutputDirectory(args.input, args.outDir);
    if (args.json)
      std::printf("%s\n", report.toJson().dump(2).c_str());
    else
      std::printf("%s", report.toTable().c_str());
    return report.ok ? kExitOk : kExitFailure;
  } catch (const Cancelled&) {
    std::fprintf(stderr, "parting: cancelled\n");
    return kExitCancelled;
  } catch (const InputError& e) {
    std::fprintf(stderr, "parting: %s\n", e.what());
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "parting: %s: %s\n", args.outDir.c_str(), e.what());
    return kExitFailure;
  }
}

int runWriteDefaultModel(const std::string& path) {
  try {
    writeObj(path, makeDefaultModel());
    return kExitOk;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "parting: %s\n", e.what());
    return kExitBadInput;
  }
}

}  // namespace parting::app
