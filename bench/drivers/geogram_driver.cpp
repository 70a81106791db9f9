// Geogram peer: Delaunay3d ("BDEL", sequential; with a THREADS argument above 1,
// "PDEL", Geogram's parallel Delaunay on that many threads) through the static
// libgeogram.a shipped by the PyPI `geogram` wheel. Prints {"seconds":
// set_vertices only, "tets": finite cells}.
// Usage: geogram_driver FILE [THREADS]
#include <geogram/basic/common.h>
#include <geogram/basic/command_line.h>
#include <geogram/basic/command_line_args.h>
#include <geogram/basic/logger.h>
#include <geogram/basic/process.h>
#include <geogram/delaunay/delaunay.h>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include "points_io.h"

int main(int argc, char** argv) {
    if (argc < 2) { std::fprintf(stderr, "usage: geogram_driver FILE [THREADS]\n"); return 2; }
    int threads = argc > 2 ? std::atoi(argv[2]) : 1;
    GEO::initialize(GEO::GEOGRAM_INSTALL_NONE);
    GEO::Logger::instance()->set_quiet(true);
    GEO::CmdLine::import_arg_group("standard");
    GEO::CmdLine::import_arg_group("algo");
    // Single thread, like every other tool in the table, unless THREADS says.
    GEO::CmdLine::set_arg("sys:multithread", threads > 1);
    GEO::Process::enable_multithreading(threads > 1);
    if (threads > 1) GEO::Process::set_max_threads((GEO::index_t)threads);
    std::vector<double> xyz = read_points(argv[1]);
    GEO::index_t n = (GEO::index_t)(xyz.size() / 3);
    GEO::Delaunay_var D = GEO::Delaunay::create(3, threads > 1 ? "PDEL" : "BDEL");
    auto t0 = std::chrono::steady_clock::now();
    D->set_vertices(n, xyz.data());
    auto t1 = std::chrono::steady_clock::now();
    double s = std::chrono::duration<double>(t1 - t0).count();
    // keeps_infinite() is false by default, so nb_cells() counts finite cells only.
    std::printf("{\"seconds\": %.6f, \"tets\": %u, \"multithreading\": %s}\n", s,
                (unsigned)D->nb_cells(), GEO::Process::multithreading_enabled() ? "true" : "false");
    std::fflush(stdout);
    std::_Exit(0);  // skip destructors / geogram's exit handlers
}
