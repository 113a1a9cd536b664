#include "relume/uv_atlas.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <unordered_map>

#include "relume/error.h"

namespace relume {
namespace {

struct Chart {
  std::vector<uint32_t> faces;
  glm::dvec3 axis{0.0};
  std::vector<glm::dvec2> corner;  // 3 per face, chart-local, then rotated to principal axes
  glm::dvec2 lo{0.0}, hi{0.0};
  bool turned = false;  // box rotated by 90 degrees for packing
  glm::dvec2 offset{0.0};
  double W() const { return turned ? hi.y - lo.y : hi.x - lo.x; }
  double H() const { return turned ? hi.x - lo.x : hi.y - lo.y; }
};

// Edge-adjacent faces of every face (non-manifold edges connect all their faces).
std::vector<std::vector<uint32_t>> FaceAdjacency(const Mesh& mesh) {
  std::unordered_map<uint64_t, std::vector<uint32_t>> edges;
  edges.reserve(mesh.faces.size() * 2);
  for (size_t f = 0; f < mesh.faces.size(); ++f) {
    for (int k = 0; k < 3; ++k) {
      uint32_t a = mesh.faces[f][k], b = mesh.faces[f][(k + 1) % 3];
      if (a > b) std::swap(a, b);
      edges[(uint64_t(a) << 32) | b].push_back(uint32_t(f));
    }
  }
  std::vector<std::vector<uint32_t>> adjacent(mesh.faces.size());
  for (auto& [key, faces] : edges) {
    for (uint32_t f : faces) {
      for (uint32_t g : faces) {
        if (f != g) adjacent[f].push_back(g);
      }
    }
  }
  return adjacent;
}

// Shelf packing of the charts' boxes (each grown by `pad` on every side), shelves `width`
// wide, tallest first; returns the height used.
double PackShelves(std::vector<Chart>& charts, const std::vector<size_t>& order, double width,
                   double pad) {
  double x = 0, y = 0, shelf = 0;
  for (size_t i : order) {
    Chart& c = charts[i];
    const double w = c.W() + 2 * pad, h = c.H() + 2 * pad;
    if (x > 0 && x + w > width) {
      y += shelf;
      x = 0;
      shelf = 0;
    }
    c.offset = {x + pad, y + pad};
    x += w;
    shelf = std::max(shelf, h);
  }
  return y + shelf;
}

// Whether two 2D triangles' interiors overlap (separating axis test over the six edge
// normals; touching along an edge or at a vertex is not overlap).
bool TrianglesOverlap(const glm::dvec2* a, const glm::dvec2* b, double eps) {
  for (int t = 0; t < 2; ++t) {
    const glm::dvec2* tri = t == 0 ? a : b;
    for (int k = 0; k < 3; ++k) {
      const glm::dvec2 e = tri[(k + 1) % 3] - tri[k];
      const glm::dvec2 n(-e.y, e.x);
      double amin = 1e300, amax = -1e300, bmin = 1e300, bmax = -1e300;
      for (int i = 0; i < 3; ++i) {
        const double pa = glm::dot(n, a[i]), pb = glm::dot(n, b[i]);
        amin = std::min(amin, pa);
        amax = std::max(amax, pa);
        bmin = std::min(bmin, pb);
        bmax = std::max(bmax, pb);
      }
      const double tol = eps * glm::length(n);
      if (amax <= bmin + tol || bmax <= amin + tol) return false;
    }
  }
  return true;
}

// The projected triangles of the chart being grown, hashed on a 2D grid, so a candidate face
// that would fold over the chart (same side of the axis, yet overlapping) is refused.
class ChartCanvas {
 public:
  ChartCanvas(double cell, double eps) : cell_(cell), eps_(eps) {}
  bool Overlaps(const glm::dvec2* t) const {
    glm::ivec2 lo, hi;
    Cells(t, &lo, &hi);
    for (int y = lo.y; y <= hi.y; ++y) {
      for (int x = lo.x; x <= hi.x; ++x) {
        const auto it = grid_.find(Key(x, y));
        if (it == grid_.end()) continue;
        for (uint32_t i : it->second) {
          if (TrianglesOverlap(t, &tris_[3 * i], eps_)) return true;
        }
      }
    }
    return false;
  }
  void Add(const glm::dvec2* t) {
    const uint32_t id = uint32_t(tris_.size() / 3);
    tris_.insert(tris_.end(), t, t + 3);
    glm::ivec2 lo, hi;
    Cells(t, &lo, &hi);
    for (int y = lo.y; y <= hi.y; ++y) {
      for (int x = lo.x; x <= hi.x; ++x) grid_[Key(x, y)].push_back(id);
    }
  }

 private:
  static uint64_t Key(int x, int y) { return (uint64_t(uint32_t(x)) << 32) | uint32_t(y); }
  void Cells(const glm::dvec2* t, glm::ivec2* lo, glm::ivec2* hi) const {
    const glm::dvec2 a = glm::min(t[0], glm::min(t[1], t[2])),
                     b = glm::max(t[0], glm::max(t[1], t[2]));
    *lo = glm::ivec2(glm::floor(a / cell_));
    *hi = glm::ivec2(glm::floor(b / cell_));
  }
  double cell_, eps_;
  std::vector<glm::dvec2> tris_;
  std::unordered_map<uint64_t, std::vector<uint32_t>> grid_;
};

struct Frame {
  glm::dvec3 e1, e2;
  explicit Frame(const glm::dvec3& a) {
    const glm::dvec3 helper = std::abs(a.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
    e1 = glm::normalize(glm::cross(helper, a));
    e2 = glm::cross(a, e1);  // (e1, e2, a) right-handed: faces stay counter-clockwise
  }
};

}  // namespace

UvAtlasReport BuildUvAtlas(Mesh* mesh, const UvAtlasOptions& o) {
  const size_t nf = mesh->faces.size();
  if (nf == 0) Fail("UV atlas: the mesh has no faces");
  std::vector<glm::dvec3> normal(nf);
  std::vector<double> area(nf);
  for (size_t f = 0; f < nf; ++f) {
    const glm::uvec3& t = mesh->faces[f];
    const glm::dvec3 p0(mesh->positions[t[0]]), p1(mesh->positions[t[1]]),
        p2(mesh->positions[t[2]]);
    const glm::dvec3 c = glm::cross(p1 - p0, p2 - p0);
    area[f] = 0.5 * glm::length(c);
    normal[f] = area[f] > 0 ? c / (2 * area[f]) : glm::dvec3(0, 0, 1);
  }
  const auto adjacent = FaceAdjacency(*mesh);
  double edge_sum = 0;
  for (const glm::uvec3& t : mesh->faces) {
    edge_sum += glm::length(mesh->positions[t[1]] - mesh->positions[t[0]]);
  }
  const double mean_edge = std::max(edge_sum / double(nf), 1e-12);
  const double cos_cone = std::cos(o.max_cone_deg * M_PI / 180);

  // Charts grown breadth-first from the largest unassigned face, within a cone around the
  // seed's normal: every face then faces the projection axis, so no triangle flips.
  std::vector<size_t> by_area(nf);
  for (size_t f = 0; f < nf; ++f) by_area[f] = f;
  std::sort(by_area.begin(), by_area.end(), [&](size_t a, size_t b) { return area[a] > area[b]; });
  std::vector<int32_t> chart_of(nf, -1);
  std::vector<Chart> charts;
  for (size_t seed : by_area) {
    if (chart_of[seed] >= 0) continue;
    Chart chart;
    chart.axis = normal[seed];
    const Frame frame(chart.axis);
    ChartCanvas canvas(2 * mean_edge, 1e-9 * mean_edge);
    auto projected = [&](uint32_t f, glm::dvec2* t) {
      for (int k = 0; k < 3; ++k) {
        const glm::dvec3 p(mesh->positions[mesh->faces[f][k]]);
        t[k] = {glm::dot(p, frame.e1), glm::dot(p, frame.e2)};
      }
    };
    const int32_t id = int32_t(charts.size());
    std::deque<uint32_t> queue = {uint32_t(seed)};
    chart_of[seed] = id;
    glm::dvec2 tri[3];
    projected(uint32_t(seed), tri);
    canvas.Add(tri);
    while (!queue.empty()) {
      const uint32_t f = queue.front();
      queue.pop_front();
      chart.faces.push_back(f);
      for (uint32_t g : adjacent[f]) {
        if (chart_of[g] >= 0 || glm::dot(normal[g], chart.axis) < cos_cone) continue;
        projected(g, tri);
        if (canvas.Overlaps(tri)) continue;
        canvas.Add(tri);
        chart_of[g] = id;
        queue.push_back(g);
      }
    }
    charts.push_back(std::move(chart));
  }

  // Orthographic projection onto the plane of the axis, then rotation to principal axes.
  double total_area = 0;
  for (Chart& c : charts) {
    const glm::dvec3 a = c.axis;
    const Frame frame(a);
    const glm::dvec3 e1 = frame.e1, e2 = frame.e2;
    glm::dvec2 mean(0.0);
    for (uint32_t f : c.faces) {
      for (int k = 0; k < 3; ++k) {
        const glm::dvec3 p(mesh->positions[mesh->faces[f][k]]);
        c.corner.push_back({glm::dot(p, e1), glm::dot(p, e2)});
        mean += c.corner.back();
      }
    }
    mean /= double(c.corner.size());
    double sxx = 0, syy = 0, sxy = 0;
    for (const glm::dvec2& q : c.corner) {
      const glm::dvec2 d = q - mean;
      sxx += d.x * d.x;
      syy += d.y * d.y;
      sxy += d.x * d.y;
    }
    const double angle = 0.5 * std::atan2(2 * sxy, sxx - syy);
    const double cs = std::cos(angle), sn = std::sin(angle);
    c.lo = glm::dvec2(1e300);
    c.hi = glm::dvec2(-1e300);
    for (glm::dvec2& q : c.corner) {
      const glm::dvec2 d = q - mean;
      q = {cs * d.x + sn * d.y, -sn * d.x + cs * d.y};
      c.lo = glm::min(c.lo, q);
      c.hi = glm::max(c.hi, q);
    }
    c.turned = (c.hi.y - c.lo.y) > (c.hi.x - c.lo.x);  // lay boxes flat for shelves
    for (uint32_t f : c.faces) total_area += area[f] * std::abs(glm::dot(normal[f], a));
  }

  // Pack at one scale; the margin is in texels of the final atlas, so iterate on the side.
  std::vector<size_t> order(charts.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(),
            [&](size_t a, size_t b) { return charts[a].H() > charts[b].H(); });
  double widest = 0, box_area = 0;
  for (const Chart& c : charts) {
    widest = std::max(widest, c.W());
    box_area += c.W() * c.H();
  }
  const double margin = o.margin_texels / double(o.resolution_hint);
  double side = std::sqrt(box_area) * 1.2, pad = 0;
  for (int round = 0; round < 12; ++round) {
    pad = 0.5 * margin * side * 1.02;
    double best_side = 1e300, best_width = 0;
    for (double f = 0.7; f <= 2.5; f += 0.05) {
      const double width = std::max(widest + 2 * pad, f * std::sqrt(box_area) + pad);
      const double height = PackShelves(charts, order, width, pad);
      const double s = std::max(width, height);
      if (s < best_side) {
        best_side = s;
        best_width = width;
      }
    }
    PackShelves(charts, order, best_width, pad);
    const bool enough = 2 * pad >= margin * best_side;
    side = best_side;
    if (enough) break;
  }
  // Charts are padded by `pad` each, so neighbours are 2*pad = margin*side apart.
  mesh->corner_uvs.assign(3 * nf, glm::vec2(0.0f));
  for (const Chart& c : charts) {
    for (size_t i = 0; i < c.faces.size(); ++i) {
      for (int k = 0; k < 3; ++k) {
        glm::dvec2 q = c.corner[3 * i + k] - c.lo;
        if (c.turned) q = {c.hi.y - c.lo.y - q.y, q.x};  // 90 degrees, orientation kept
        const glm::dvec2 uv = (q + c.offset) / side;
        mesh->corner_uvs[3 * c.faces[i] + k] =
            glm::vec2(glm::clamp(uv, glm::dvec2(0.0), glm::dvec2(1.0)));
      }
    }
  }
  UvAtlasReport report;
  report.charts = charts.size();
  report.utilisation = total_area / (side * side);
  return report;
}

}  // namespace relume
