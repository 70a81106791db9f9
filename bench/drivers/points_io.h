// Shared reader of the benchmark's point files: little-endian u64 count, then
// count triples of little-endian f64 (x, y, z). (x86-64 is little-endian.)
#pragma once
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <vector>

static std::vector<double> read_points(const char* path) {
    FILE* f = std::fopen(path, "rb");
    if (!f) { std::perror(path); std::exit(2); }
    std::uint64_t n = 0;
    if (std::fread(&n, 8, 1, f) != 1) { std::fprintf(stderr, "%s: no header\n", path); std::exit(2); }
    std::vector<double> xyz(3 * n);
    if (n && std::fread(xyz.data(), 8, 3 * n, f) != 3 * n) {
        std::fprintf(stderr, "%s: truncated\n", path); std::exit(2);
    }
    std::fclose(f);
    return xyz;
}
