// Checked readers for the sizes and float arrays that network and normaliser records carry.
#pragma once
#include <cstddef>
#include <string_view>
#include <vector>

#include "io/record.hpp"

namespace wh::nn {

// An integer field in [1, max]; errors name the record and field.
int read_size(const io::Fields& f, std::string_view key, int max);
// An array of integers, each in [1, max], at most max_count of them.
std::vector<int> read_sizes(const io::Fields& f, std::string_view key, int max, size_t max_count);
// Exactly n finite numbers representable as float32, written to out.
void read_floats_into(const io::Fields& f, std::string_view key, float* out, size_t n);

}  // namespace wh::nn
