// Scripted editor sessions (`parting edit --script FILE`), for end-to-end
// tests under Xvfb and for reproducible demos. One command per line, '#'
// starts a comment. Commands run in order, one per frame unless they wait;
// the UI keeps drawing while a command waits.
//   load PATH | load <default>        open a mesh or session
//   set NAME VALUE                    gamma, lambda, directions, restarts, seed, shell (0/1),
//                                     arap_iterations, process (mold|mill|print|surface)
//                                     (recorded for undo like a panel edit)
//   brush off|no-seam|no-deform       brush mode
//   radius R                          brush radius, fraction of the bounding-box diagonal
//   view NAME                         +x -x +y -y +z -z iso part
//   stroke X0 Y0 X1 Y1 [STEPS]        drag the brush from (X0,Y0) to (X1,Y1), window fractions 0..1
//   stroke_across_seam [LENGTH]       frame a seam between the two largest parts and, 0.3 s later,
//                                     drag across it (LENGTH in brush radii, default 4); fails if
//                                     there is no seam
//   erase_stroke ...                  like stroke, with the erase modifier
//   undo | redo
//   run | stop | restart | deform
//   pieces                            make the process's solids, keep them up to date, show them
//   orbit DEGREES SECONDS             turn the camera about its up axis, a step every frame (a drag)
//   wait SECONDS                      keep drawing
//   wait_converged [TIMEOUT]          until the worker converged for the current constraints and is idle
//   wait_sets [TIMEOUT]               until the candidate sets exist
//   wait_pieces [TIMEOUT]             until up-to-date pieces are shown and the worker is idle
//   save PATH                         save the session
//   export DIR                        write the CLI's output directory
//   quit
#pragma once

#include "ui/editor_state.h"

#include <Eigen/Core>

#include <string>
#include <vector>

namespace parting {

/// What a script can do; implemented by the editor.
class ScriptHost {
 public:
  virtual ~ScriptHost() = default;
  virtual EditorState& state() = 0;
  /// Drags the brush through window pixels (the real picking path).
  virtual void stroke(const std::vector<Eigen::Vector2d>& pixels, bool erase) = 0;
  virtual bool workerIdle() const = 0;
  virtual Eigen::Vector2i windowSize() const = 0;
  virtual void open(const std::string& path) = 0;
};

class EditorScript {
 public:
  /// Reads the file; throws InputError naming the file and line on an unknown command.
  static EditorScript load(const std::string& path);
  /// Runs commands until one waits or the script ends; `now` in seconds.
  void tick(ScriptHost& host, double now);
  bool finished() const { return next_ >= lines_.size() && !waiting_; }
  /// An `orbit` is turning the camera (its frames are logged apart).
  bool orbiting() const { return waiting_ && next_ < lines_.size() && lines_[next_].words[0] == "orbit"; }
  bool failed() const { return !error_.empty(); }
  const std::string& error() const { return error_; }

 private:
  struct Line {
    int number;
    std::vector<std::string> words;
  };
  bool execute(ScriptHost& host, const Line& line, double now);  // false = still waiting
  std::string path_;
  std::vector<Line> lines_;
  size_t next_ = 0;
  bool waiting_ = false;
  double waitStart_ = 0.0;
  double orbited_ = 0.0;  ///< degrees the running `orbit` has turned
  std::vector<Vec3> seamPath_;  ///< world points of the stroke `stroke_across_seam` aimed at
  std::string error_;
};

}  // namespace parting
