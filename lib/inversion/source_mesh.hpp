// The source-plane mesh: the Delaunay triangulation (CGAL, exact predicates) of the source
// pixel centres, whose dual is the Voronoi tessellation the paper's software uses
// (notes/pyautolens.md §6.2). Gives
//   - the neighbour graph (Delaunay edges = Voronoi ridges), for the regularisation;
//   - the nearest centre of a point by a greedy walk on that graph: on a Delaunay graph, a
//     vertex that is not the nearest to p always has a neighbour nearer to p, so the walk
//     ends at the exact nearest centre (the nearest-cell mapping);
//   - barycentric weights of a point over its enclosing triangle (visibility walk), and for
//     a point outside the convex hull the linear weights of its nearest point on the hull
//     (the projection onto a convex polygon is continuous, so the weights are too).
// Coordinates in arcsec (source plane). Degenerate meshes (fewer than 3 centres, coincident
// or collinear centres, non-finite coordinates) throw core::NumericalError.
#pragma once

#include <array>
#include <cstddef>
#include <new>
#include <vector>

namespace sublens::inversion {

struct Barycentric {
  std::array<int, 3> vertex{-1, -1, -1};  // -1 marks an unused slot
  std::array<double, 3> weight{0, 0, 0};  // non-negative, summing to 1
};

class SourceMesh {
 public:
  // coincident_tolerance [arcsec]: shorter Delaunay edges reject the mesh. labels (optional,
  // count entries) are the indices that error messages name for each point.
  SourceMesh(const double* x, const double* y, int count, double coincident_tolerance,
             const int* labels = nullptr);

  int size() const { return static_cast<int>(x_.size()); }
  const std::vector<double>& x() const { return x_; }
  const std::vector<double>& y() const { return y_; }

  // Neighbours of vertex v: neighbours()[neighbour_start()[v] .. neighbour_start()[v+1]).
  const std::vector<int>& neighbour_start() const { return neighbour_start_; }
  const std::vector<int>& neighbours() const { return neighbours_; }

  int triangle_count() const { return static_cast<int>(triangle_vertices_.size() / 3); }
  // Counter-clockwise vertices of triangle t: [3t, 3t+3); neighbour across from vertex e:
  // triangle_neighbours()[3t + e], -1 on the convex hull.
  const std::vector<int>& triangle_vertices() const { return triangle_vertices_; }
  const std::vector<int>& triangle_neighbours() const { return triangle_neighbours_; }

  // Exact nearest centre of (px, py), walking from hint (any vertex index).
  int nearest(double px, double py, int hint) const;

  // Barycentric weights of (px, py); triangle_hint is the start triangle and is updated to
  // the triangle where the walk ended (pass the previous point's value for speed).
  Barycentric interpolate(double px, double py, int& triangle_hint) const;

  // A triangle incident to vertex v (a good start for interpolate()).
  int triangle_of_vertex(int v) const { return vertex_triangle_[v]; }

 private:
  int nearest_brute_force(double px, double py) const;
  Barycentric hull_projection(double px, double py) const;

  std::vector<double> x_, y_;
  std::vector<int> neighbour_start_, neighbours_;
  std::vector<double> neighbour_x_, neighbour_y_;  // coordinates of neighbours_[k]
  // Vertex v's neighbours in 8-lane chunks [chunk_start_[v], chunk_start_[v+1]), padded
  // with +inf coordinates and vertex -1; 64-byte aligned for aligned vector loads.
  template <class T>
  struct Aligned64 {
    using value_type = T;
    Aligned64() = default;
    template <class U>
    Aligned64(const Aligned64<U>&) {}
    T* allocate(std::size_t n) { return static_cast<T*>(::operator new(n * sizeof(T), std::align_val_t{64})); }
    void deallocate(T* p, std::size_t) { ::operator delete(p, std::align_val_t{64}); }
    bool operator==(const Aligned64&) const { return true; }
  };
  std::vector<int> chunk_start_, chunk_vertex_;
  std::vector<double, Aligned64<double>> chunk_x_, chunk_y_;
  std::vector<int> triangle_vertices_, triangle_neighbours_;
  std::vector<int> vertex_triangle_;
  std::vector<int> hull_edges_;  // pairs (a, b)
  int max_walk_steps_ = 0;
};

}  // namespace sublens::inversion
