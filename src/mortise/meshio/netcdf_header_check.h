#pragma once
// A light check of the header of a netCDF classic file (CDF-1, CDF-2, CDF-5: what Exodus II
// files are) before libnetcdf opens it. libnetcdf trusts the counts and lengths of the header: a
// damaged name length or dimension makes it allocate and clear gigabytes, which takes tens of
// seconds before it reports an error (issue 13). This walks the header (dimensions, attributes,
// variables) and checks every count and length against the bytes that remain in the file, every
// name against netCDF's 256-character limit, every dimension id, and that every fixed-size
// variable lies inside the file. netCDF-4 (HDF5) files are left to the library.
#include <cstdint>
#include <span>
#include <string>

namespace mortise::meshio {

/// Throws mortise::InputError naming `file` and the byte offset of the first problem in the
/// header found in `bytes` (the file's first bytes; `file_size` its whole size). Returns normally
/// for files that are not netCDF classic files and for headers longer than `bytes`.
void check_netcdf_header(std::span<const unsigned char> bytes, std::uint64_t file_size,
                         const std::string& file);

}  // namespace mortise::meshio
