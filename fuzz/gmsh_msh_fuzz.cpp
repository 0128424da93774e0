// libFuzzer target: a Gmsh .msh file (docs/reliability.md, "Coverage-guided fuzzing"). The text
// check (meshio/gmsh_text_check.h) on the bytes, then, as `mortise` does, the whole reader on the
// bytes written to a file: check again, libgmsh reads it, the model is converted.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "common.h"
#include "mortise/meshio/gmsh_reader.h"
#include "mortise/meshio/gmsh_text_check.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const mortise::fuzz::ScratchFile scratch(".msh");
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  bool checked = false;
  mortise::fuzz::expect_clean(
      [&] { checked = mortise::meshio::check_gmsh_text(text, "fuzz.msh"); });
  // Only what the check passed as checked reaches libgmsh (which crashes on some damaged files:
  // that is why the check exists); read_gmsh runs the check itself as well. Binary files and the
  // 3.0 and 4.0 formats, which the check leaves to Gmsh unchecked, are not fed to libgmsh: a
  // damaged binary file makes it allocate gigabytes (tests/data/gmsh_unchecked/), a known
  // limit of the check, not what this target looks for.
  if (checked)
    mortise::fuzz::expect_clean(
        [&] { (void)mortise::meshio::read_gmsh(scratch.write(data, size)); });
  return 0;
}
