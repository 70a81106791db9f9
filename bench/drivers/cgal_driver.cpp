// CGAL peer: Delaunay_triangulation_3 with the EPICK kernel, built by range insert
// (which spatially sorts). Prints {"seconds": construction only, "tets": finite cells}.
// Build: g++ -O3 -DNDEBUG cgal_driver.cpp -lgmp -lmpfr
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Delaunay_triangulation_3.h>
#include <chrono>
#include <cstdio>
#include "points_io.h"

typedef CGAL::Exact_predicates_inexact_constructions_kernel K;
typedef CGAL::Delaunay_triangulation_3<K> DT;
typedef K::Point_3 Point;

int main(int argc, char** argv) {
    if (argc < 2) { std::fprintf(stderr, "usage: cgal_driver FILE\n"); return 2; }
    std::vector<double> xyz = read_points(argv[1]);
    std::vector<Point> pts;
    pts.reserve(xyz.size() / 3);
    for (std::size_t i = 0; i + 2 < xyz.size(); i += 3) pts.emplace_back(xyz[i], xyz[i + 1], xyz[i + 2]);
    std::vector<double>().swap(xyz);
    auto t0 = std::chrono::steady_clock::now();
    DT T;
    T.insert(pts.begin(), pts.end());
    auto t1 = std::chrono::steady_clock::now();
    double s = std::chrono::duration<double>(t1 - t0).count();
    std::printf("{\"seconds\": %.6f, \"tets\": %zu}\n", s, (std::size_t)T.number_of_finite_cells());
    std::fflush(stdout);
    std::_Exit(0);  // skip the destructor: not part of construction
}
