// What a run fabricated, in words (issue #5): the lines `parting segment`
// prints after a mill, mold or print run, and the editor's Pieces section
// shows. One function makes them for both, so the CLI and the editor never
// tell the user different things about the same result.
#pragma once

#include "core/pipeline.h"

#include <string>
#include <vector>

namespace parting {

/// One line of the summary; `problem` marks a line that reports something the
/// user must act on (a failed solid check, stuck mold pieces, needed support).
struct SummaryLine {
  std::string text;
  bool problem = false;
};

/// The summary of result.mill, result.mold and result.print (whichever are
/// set): the settings, one line per piece, and the verdict (removal order,
/// support). Empty for --process surface. Lines carry no "parting: " prefix.
std::vector<SummaryLine> processSummary(const PipelineResult& result);

}  // namespace parting
