// libFuzzer target: an Exodus II mesh (docs/reliability.md, "Coverage-guided fuzzing"). The
// netCDF header check (meshio/netcdf_header_check.h) on the bytes, then the Exodus reader on the
// bytes written to a file (which checks the header again before libnetcdf opens it).
#include <cstddef>
#include <cstdint>
#include <span>

#include "common.h"
#include "mortise/meshio/exodus_reader.h"
#include "mortise/meshio/netcdf_header_check.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const mortise::fuzz::ScratchFile scratch(".exo");
  bool checked = false;
  mortise::fuzz::expect_clean([&] {
    mortise::meshio::check_netcdf_header(std::span<const unsigned char>(data, size), size,
                                         "fuzz.exo");
    checked = true;
  });
  if (checked)
    mortise::fuzz::expect_clean(
        [&] { (void)mortise::meshio::read_exodus(scratch.write(data, size)); });
  return 0;
}
