#pragma once
// libexodus 6.02 trusts the layout of the file it opens: it reads a variable whole into a buffer
// sized from the dimensions the Exodus II conventions give it (`connect3` into num_el_in_blk3 x
// num_nod_per_el3 values, `node_ns2` into num_nod_ns2, ...), and a global attribute such as
// `version` into a single number. A damaged or hostile file whose variable uses other dimensions,
// or whose attribute has several values, made it write past those buffers (heap corruption, seen
// by the fuzzer). Before libexodus opens a file, this opens it with libnetcdf and checks every
// variable and attribute libexodus reads that way (netCDF classic and netCDF-4 files alike), and
// that no dimension is longer than the file can hold.
#include <cstdint>
#include <filesystem>
#include <string>

namespace mortise::meshio {

/// The most values a file of `file_size` bytes can declare for one count (a dimension, the
/// entries of a block or set): 64 per byte, room for heavy compression. A larger count is a
/// damaged file, refused before anything is allocated for it (here for every dimension, in
/// exodus_reader.cpp for the products of dimensions).
std::uintmax_t max_declared_values(std::uintmax_t file_size);

/// Throws mortise::InputError naming `file` and the variable, dimension or attribute at fault;
/// libnetcdf failing to open the file is an InputError too.
void check_exodus_layout(const std::filesystem::path& path, const std::string& file);

}  // namespace mortise::meshio
