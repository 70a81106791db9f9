// CGAL peer, parallel: Delaunay_triangulation_3 with the EPICK kernel on a
// Parallel_tag data structure (TBB) and a spatial lock grid, built by range
// insert on THREADS threads. Prints {"seconds": construction only, "tets": finite cells}.
// Build: g++ -O3 -DNDEBUG -DCGAL_LINKED_WITH_TBB cgal_par_driver.cpp -ltbb -ltbbmalloc -lgmp -lmpfr
// Usage: cgal_par_driver FILE THREADS
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Delaunay_triangulation_3.h>
#include <CGAL/Delaunay_triangulation_cell_base_3.h>
#include <CGAL/Triangulation_vertex_base_3.h>
#include <tbb/global_control.h>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include "points_io.h"

typedef CGAL::Exact_predicates_inexact_constructions_kernel K;
typedef CGAL::Triangulation_data_structure_3<CGAL::Triangulation_vertex_base_3<K>,
                                             CGAL::Delaunay_triangulation_cell_base_3<K>,
                                             CGAL::Parallel_tag> Tds;
typedef CGAL::Delaunay_triangulation_3<K, Tds> DT;
typedef K::Point_3 Point;

int main(int argc, char** argv) {
    if (argc < 3) { std::fprintf(stderr, "usage: cgal_par_driver FILE THREADS\n"); return 2; }
    int threads = std::atoi(argv[2]);
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
    std::vector<double> xyz = read_points(argv[1]);
    std::vector<Point> pts;
    pts.reserve(xyz.size() / 3);
    double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
    for (std::size_t i = 0; i + 2 < xyz.size(); i += 3) {
        pts.emplace_back(xyz[i], xyz[i + 1], xyz[i + 2]);
        for (int k = 0; k < 3; k++) {
            lo[k] = std::min(lo[k], xyz[i + k]);
            hi[k] = std::max(hi[k], xyz[i + k]);
        }
    }
    std::vector<double>().swap(xyz);
    auto t0 = std::chrono::steady_clock::now();
    DT::Lock_data_structure locks(CGAL::Bbox_3(lo[0], lo[1], lo[2], hi[0], hi[1], hi[2]), 50);
    DT T(pts.begin(), pts.end(), &locks);
    auto t1 = std::chrono::steady_clock::now();
    double s = std::chrono::duration<double>(t1 - t0).count();
    std::printf("{\"seconds\": %.6f, \"tets\": %zu}\n", s, (std::size_t)T.number_of_finite_cells());
    std::fflush(stdout);
    std::_Exit(0);
}
