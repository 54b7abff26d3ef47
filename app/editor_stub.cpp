// Placeholder until the editor (app/editor.cpp) is wired in.
#include "app/commands.h"

#include <cstdio>

namespace parting::app {

int runEditorOnDefaultModel() {
  std::fprintf(stderr, "parting: this build has no editor; running the headless job on the built-in model\n");
  return runDefaultJob("parting-default-out", false);
}

}  // namespace parting::app
