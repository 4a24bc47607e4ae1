// GCC 12 reports a false -Wmaybe-uninitialized inside its own AVX-512 reduction intrinsics
// (_mm512_reduce_min_pd; GCC bug 105593).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

#include "inversion/source_mesh.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>

#if defined(__AVX512F__)
#include <immintrin.h>
#endif

#include <CGAL/Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include "core/error.hpp"

namespace sublens::inversion {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using VertexBase = CGAL::Triangulation_vertex_base_with_info_2<int, Kernel>;
using FaceBase = CGAL::Triangulation_face_base_with_info_2<int, Kernel>;
using DataStructure = CGAL::Triangulation_data_structure_2<VertexBase, FaceBase>;
using Delaunay = CGAL::Delaunay_triangulation_2<Kernel, DataStructure>;

// Twice the signed area of (a, b, p): > 0 when p is left of a -> b.
inline double orient(double ax, double ay, double bx, double by, double px, double py) {
  return (bx - ax) * (py - ay) - (by - ay) * (px - ax);
}

}  // namespace

SourceMesh::SourceMesh(const double* x, const double* y, int count, double coincident_tolerance,
                       const int* labels) {
  auto label = [&](int i) { return std::to_string(labels ? labels[i] : i); };
  if (count < 3)
    throw core::NumericalError("source mesh: too few source pixels; got " +
                               std::to_string(count) + "; expected at least 3");
  x_.assign(x, x + count);
  y_.assign(y, y + count);
  std::vector<std::pair<Kernel::Point_2, int>> points;
  points.reserve(count);
  for (int i = 0; i < count; ++i) {
    if (!std::isfinite(x[i]) || !std::isfinite(y[i]))
      throw core::NumericalError("source mesh: source pixel centre " + label(i) +
                                 " is not finite; got (" + core::to_string_exact(x[i]) + ", " +
                                 core::to_string_exact(y[i]) + "); expected finite coordinates");
    points.emplace_back(Kernel::Point_2(x[i], y[i]), i);
  }
  Delaunay triangulation;
  triangulation.insert(points.begin(), points.end());
  if (static_cast<int>(triangulation.number_of_vertices()) < count)
    throw core::NumericalError(
        "source mesh: coincident source pixel centres; got " +
        std::to_string(count - static_cast<int>(triangulation.number_of_vertices())) +
        " duplicates among " + std::to_string(count) + " centres; expected distinct centres");
  if (triangulation.dimension() < 2)
    throw core::NumericalError("source mesh: all " + std::to_string(count) +
                               " source pixel centres are collinear; expected a 2-D mesh");

  // Triangles.
  int t = 0;
  for (auto face = triangulation.finite_faces_begin(); face != triangulation.finite_faces_end();
       ++face)
    face->info() = t++;
  triangle_vertices_.resize(3 * t);
  triangle_neighbours_.resize(3 * t);
  vertex_triangle_.assign(count, -1);
  for (auto face = triangulation.finite_faces_begin(); face != triangulation.finite_faces_end();
       ++face) {
    const int id = face->info();
    for (int e = 0; e < 3; ++e) {
      const int v = face->vertex(e)->info();
      triangle_vertices_[3 * id + e] = v;
      if (vertex_triangle_[v] < 0) vertex_triangle_[v] = id;
      const auto other = face->neighbor(e);
      triangle_neighbours_[3 * id + e] = triangulation.is_infinite(other) ? -1 : other->info();
      if (triangle_neighbours_[3 * id + e] < 0) {
        hull_edges_.push_back(face->vertex((e + 1) % 3)->info());
        hull_edges_.push_back(face->vertex((e + 2) % 3)->info());
      }
    }
  }

  // Neighbour graph from the finite edges.
  std::vector<std::pair<int, int>> edges;
  edges.reserve(3 * count);
  const double tolerance2 = coincident_tolerance * coincident_tolerance;
  for (auto edge = triangulation.finite_edges_begin(); edge != triangulation.finite_edges_end();
       ++edge) {
    const int a = edge->first->vertex((edge->second + 1) % 3)->info();
    const int b = edge->first->vertex((edge->second + 2) % 3)->info();
    const double dx = x_[a] - x_[b], dy = y_[a] - y_[b];
    if (dx * dx + dy * dy <= tolerance2)
      throw core::NumericalError("source mesh: source pixel centres " + label(a) + " and " +
                                 label(b) + " coincide; got distance " +
                                 core::to_string_exact(std::sqrt(dx * dx + dy * dy)) +
                                 " arcsec; expected more than " +
                                 core::to_string_exact(coincident_tolerance));
    edges.emplace_back(a, b);
    edges.emplace_back(b, a);
  }
  // Neighbour lists in ascending order: a two-pass counting sort of the (distinct) pairs,
  // by the second vertex then stably by the first (the order std::sort gives, at a fifth
  // of its cost for ~6k pairs).
  std::vector<int> by_second(count + 1, 0), by_second_order(edges.size());
  for (const auto& e : edges) ++by_second[e.second + 1];
  for (int v = 0; v < count; ++v) by_second[v + 1] += by_second[v];
  for (std::size_t k = 0; k < edges.size(); ++k) by_second_order[by_second[edges[k].second]++] = static_cast<int>(k);
  neighbour_start_.assign(count + 1, 0);
  for (const auto& e : edges) ++neighbour_start_[e.first + 1];
  for (int v = 0; v < count; ++v) neighbour_start_[v + 1] += neighbour_start_[v];
  neighbours_.resize(edges.size());
  {
    std::vector<int> fill(neighbour_start_.begin(), neighbour_start_.end() - 1);
    for (int k : by_second_order) neighbours_[fill[edges[k].first]++] = edges[k].second;
  }
  neighbour_x_.resize(neighbours_.size());
  neighbour_y_.resize(neighbours_.size());
  for (std::size_t k = 0; k < neighbours_.size(); ++k) {
    neighbour_x_[k] = x_[neighbours_[k]];
    neighbour_y_[k] = y_[neighbours_[k]];
  }
  // The same lists in 8-lane chunks, padded with +inf (never nearer), for nearest().
  chunk_start_.assign(count + 1, 0);
  for (int v = 0; v < count; ++v)
    chunk_start_[v + 1] = chunk_start_[v] + (neighbour_start_[v + 1] - neighbour_start_[v] + 7) / 8;
  const std::size_t lanes = 8 * static_cast<std::size_t>(chunk_start_[count]);
  chunk_x_.assign(lanes, std::numeric_limits<double>::infinity());
  chunk_y_.assign(lanes, std::numeric_limits<double>::infinity());
  chunk_vertex_.assign(lanes, -1);
  for (int v = 0; v < count; ++v)
    for (int k = neighbour_start_[v]; k < neighbour_start_[v + 1]; ++k) {
      const std::size_t lane = 8 * static_cast<std::size_t>(chunk_start_[v]) + (k - neighbour_start_[v]);
      chunk_x_[lane] = neighbour_x_[k];
      chunk_y_[lane] = neighbour_y_[k];
      chunk_vertex_[lane] = neighbours_[k];
    }
  max_walk_steps_ = 4 * count + 16;
}

int SourceMesh::nearest_brute_force(double px, double py) const {
  int best = 0;
  double best_d2 = std::numeric_limits<double>::infinity();
  for (int v = 0; v < size(); ++v) {
    const double dx = x_[v] - px, dy = y_[v] - py, d2 = dx * dx + dy * dy;
    if (d2 < best_d2) best_d2 = d2, best = v;
  }
  return best;
}

// Squared distance, written with an explicit fma so that the scalar and the 8-lane paths
// below round identically (and so pick the same vertex in every tie).
static inline double distance2(double ax, double ay, double px, double py) {
  const double dx = ax - px, dy = ay - py;
  return std::fma(dx, dx, dy * dy);
}

// Measured and slower (issue 7 item 6): returning early when p lies in v's inner disc (half
// the nearest-centre distance) before looking at the neighbours: mapping 2.8-2.9 ms
// against 2.2-2.6.
int SourceMesh::nearest(double px, double py, int hint) const {
  int v = (hint >= 0 && hint < size()) ? hint : 0;
  double d2 = distance2(x_[v], y_[v], px, py);
#if defined(__AVX512F__)
  // Eight neighbours per step (lists padded with +inf): the first neighbour at the smallest
  // distance, if strictly nearer, as the scalar loop picks it.
  const __m512d qx = _mm512_set1_pd(px), qy = _mm512_set1_pd(py);
  for (int step = 0; step < max_walk_steps_; ++step) {
    int best = -1;
    double best_d2 = d2;
    for (int c = chunk_start_[v]; c < chunk_start_[v + 1]; ++c) {
      const __m512d ux = _mm512_sub_pd(_mm512_load_pd(chunk_x_.data() + 8 * c), qx);
      const __m512d uy = _mm512_sub_pd(_mm512_load_pd(chunk_y_.data() + 8 * c), qy);
      const __m512d u2 = _mm512_fmadd_pd(ux, ux, _mm512_mul_pd(uy, uy));
      if (_mm512_cmp_pd_mask(u2, _mm512_set1_pd(best_d2), _CMP_LT_OQ)) {
        best_d2 = _mm512_reduce_min_pd(u2);
        const unsigned lanes = _mm512_cmp_pd_mask(u2, _mm512_set1_pd(best_d2), _CMP_EQ_OQ);
        best = 8 * c + __builtin_ctz(lanes);
      }
    }
    if (best < 0) return v;
    v = chunk_vertex_[best];
    d2 = best_d2;
  }
#else
  for (int step = 0; step < max_walk_steps_; ++step) {
    int best = -1;
    double best_d2 = d2;
    // The neighbours' coordinates sit beside the neighbour list: contiguous loads, no
    // dependent index load per candidate.
    for (int k = neighbour_start_[v]; k < neighbour_start_[v + 1]; ++k) {
      const double u2 = distance2(neighbour_x_[k], neighbour_y_[k], px, py);
      if (u2 < best_d2) best_d2 = u2, best = k;
    }
    if (best < 0) return v;
    v = neighbours_[best];
    d2 = best_d2;
  }
#endif
  return nearest_brute_force(px, py);  // unreachable on a valid Delaunay graph
}

Barycentric SourceMesh::hull_projection(double px, double py) const {
  Barycentric out;
  double best_d2 = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < hull_edges_.size(); k += 2) {
    const int a = hull_edges_[k], b = hull_edges_[k + 1];
    const double ex = x_[b] - x_[a], ey = y_[b] - y_[a];
    const double length2 = ex * ex + ey * ey;
    double s = ((px - x_[a]) * ex + (py - y_[a]) * ey) / length2;
    s = std::clamp(s, 0.0, 1.0);
    const double qx = x_[a] + s * ex - px, qy = y_[a] + s * ey - py;
    const double d2 = qx * qx + qy * qy;
    if (d2 < best_d2) {
      best_d2 = d2;
      out.vertex = {a, b, -1};
      out.weight = {1.0 - s, s, 0.0};
    }
  }
  return out;
}

Barycentric SourceMesh::interpolate(double px, double py, int& triangle_hint) const {
  int t = (triangle_hint >= 0 && triangle_hint < triangle_count()) ? triangle_hint : 0;
  // Visibility walk; it terminates on a Delaunay triangulation. Starting the edge tests at a
  // rotating offset avoids the (round-off) cycles of a fixed order.
  static constexpr int kNext[5] = {1, 2, 0, 1, 2};  // (e + 1) % 3 = kNext[e], (e + 2) % 3 = kNext[e + 1]
  int rotation = 0;                                  // step % 3
  for (int step = 0; step < max_walk_steps_; ++step, rotation = rotation == 2 ? 0 : rotation + 1) {
    const int* v = &triangle_vertices_[3 * t];
    int exit_edge = -1;
    double area[3];  // twice the signed sub-triangle areas opposite each vertex
    for (int r = 0; r < 3; ++r) {
      const int e = r + rotation < 3 ? r + rotation : r + rotation - 3;
      const int a = v[kNext[e]], b = v[kNext[e + 1]];
      area[e] = orient(x_[a], y_[a], x_[b], y_[b], px, py);
      if (area[e] < 0) {
        exit_edge = e;
        break;
      }
    }
    if (exit_edge < 0) {  // inside (or on the boundary of) t: the tests' areas are the weights
      triangle_hint = t;
      Barycentric out;
      double total = 0;
      for (int e = 0; e < 3; ++e) {
        out.vertex[e] = v[e];
        out.weight[e] = std::max(0.0, area[e]);
        total += out.weight[e];
      }
      if (!(total > 0)) return hull_projection(px, py);  // a zero-area sliver
      for (double& w : out.weight) w /= total;
      return out;
    }
    const int next = triangle_neighbours_[3 * t + exit_edge];
    if (next < 0) {  // left through the convex hull
      triangle_hint = t;
      return hull_projection(px, py);
    }
    t = next;
  }
  triangle_hint = t;
  // Round-off cycle on a degenerate mesh: fall back to the nearest centre.
  Barycentric out;
  out.vertex = {nearest_brute_force(px, py), -1, -1};
  out.weight = {1.0, 0.0, 0.0};
  return out;
}

}  // namespace sublens::inversion
