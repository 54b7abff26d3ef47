// One error vocabulary for core: exceptions that carry their context so the
// app can print one line ("file: problem") and exit non-zero.
#pragma once

#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace parting {

/// Unreadable, malformed or unusable input (a mesh, a constraint file, a parameter).
/// `what()` is one line naming the file (when there is one) and the problem.
class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& message) : std::runtime_error(message) {}
  InputError(const std::string& file, const std::string& problem)
      : std::runtime_error(file.empty() ? problem : file + ": " + problem) {}
};

/// Thrown by a stage when its cancel flag was raised (see Progress).
class Cancelled : public std::runtime_error {
 public:
  Cancelled() : std::runtime_error("cancelled") {}
};

/// The constraints cannot all be met (Sec 5.3: infeasible user constraints, or
/// hard terms of Eq. 6-7 left in the converged labeling). Carries the faces
/// involved (prepared-mesh face ids) so callers can show where.
class InfeasibleError : public std::runtime_error {
 public:
  InfeasibleError(const std::string& message, std::vector<int> faces)
      : std::runtime_error(message), faces_(std::move(faces)) {}
  const std::vector<int>& faces() const { return faces_; }

 private:
  std::vector<int> faces_;
};

}  // namespace parting
