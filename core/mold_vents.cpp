#include "core/mold_vents.h"

#include <algorithm>
#include <cstring>
#include <numeric>
#include <unordered_map>

namespace parting {
namespace {

struct PositionHash {
  size_t operator()(const Vec3& p) const {
    uint64_t bits[3];
    std::memcpy(bits, p.data(), sizeof bits);
    return bits[0] * 0x9E3779B97F4A7C15ull ^ (bits[1] + 0x7F4A7C15ull) * 0xBF58476D1CE4E5B9ull ^ bits[2];
  }
};

/// The parts' vertices welded where their positions are equal (the seams:
/// the parts come from one mesh), with each vertex's neighbours and parts.
struct WeldedCast {
  std::vector<Vec3> points;
  std::vector<std::vector<int>> neighbours, parts;
};

WeldedCast weld(const std::vector<TriMesh>& parts) {
  WeldedCast w;
  std::unordered_map<Vec3, int, PositionHash> index;
  for (int p = 0; p < static_cast<int>(parts.size()); ++p) {
    std::vector<int> id(parts[p].V.size(), -1);
    std::vector<char> used(parts[p].V.size(), 0);
    for (const Face& t : parts[p].F) used[t[0]] = used[t[1]] = used[t[2]] = 1;
    for (size_t v = 0; v < parts[p].V.size(); ++v) {
      if (!used[v]) continue;  // a vertex no face of this part uses is not on its surface
      const auto [it, added] = index.emplace(parts[p].V[v], static_cast<int>(w.points.size()));
      if (added) w.points.push_back(parts[p].V[v]), w.neighbours.emplace_back(), w.parts.emplace_back();
      id[v] = it->second;
      if (w.parts[it->second].empty() || w.parts[it->second].back() != p) w.parts[it->second].push_back(p);
    }
    for (const Face& t : parts[p].F)
      for (int k = 0; k < 3; ++k) w.neighbours[id[t[k]]].push_back(id[t[(k + 1) % 3]]);
  }
  for (std::vector<int>& n : w.neighbours) {
    // Each face lists an edge once per direction; both ends need both.
    std::sort(n.begin(), n.end());
    n.erase(std::unique(n.begin(), n.end()), n.end());
  }
  for (size_t v = 0; v < w.neighbours.size(); ++v)
    for (const int u : std::vector<int>(w.neighbours[v]))
      if (!std::binary_search(w.neighbours[u].begin(), w.neighbours[u].end(), int(v))) w.neighbours[u].push_back(int(v));
  return w;
}

}  // namespace

std::vector<AirPocket> airPockets(const std::vector<TriMesh>& parts, const Vec3& upIn, double depth) {
  const WeldedCast w = weld(parts);
  const int n = static_cast<int>(w.points.size());
  if (n == 0 || !(upIn.norm() > 0.0)) return {};
  const Vec3 up = upIn.normalized();
  std::vector<double> h(n);
  for (int v = 0; v < n; ++v) h[v] = up.dot(w.points[v]);
  // Ties broken by index, so that a flat top has exactly one maximum.
  const auto higher = [&](int a, int b) { return h[a] != h[b] ? h[a] > h[b] : a < b; };
  std::vector<int> maxima;
  for (int v = 0; v < n; ++v)
    if (std::all_of(w.neighbours[v].begin(), w.neighbours[v].end(), [&](int u) { return higher(v, u); }))
      maxima.push_back(v);
  std::sort(maxima.begin(), maxima.end(), higher);
  std::vector<int> flooded(n, -1), stack;
  std::vector<AirPocket> pockets;
  for (const int m : maxima) {
    if (flooded[m] >= 0) continue;  // inside a higher maximum's flood: its air goes there
    bool escapes = false;
    flooded[m] = m;
    stack.assign(1, m);
    while (!stack.empty() && !escapes) {
      const int v = stack.back();
      stack.pop_back();
      for (const int u : w.neighbours[v]) {
        // Higher ground within the depth, or a higher maximum's flood (from which a
        // path stays above this one's level up to that maximum): the air goes there.
        if (higher(u, m) || (flooded[u] >= 0 && flooded[u] != m)) {
          escapes = true;
          break;
        }
        if (flooded[u] < 0 && h[u] >= h[m] - depth) flooded[u] = m, stack.push_back(u);
      }
    }
    if (!escapes) pockets.push_back({w.points[m], w.parts[m]});
  }
  return pockets;
}

}  // namespace parting
