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
  mortise::fuzz::expect_clean([&] {
    mortise::meshio::check_gmsh_text(text, "fuzz.msh");
    checked = true;
  });
  // Only what the check lets through reaches libgmsh (which crashes on some damaged files: that
  // is why the check exists); read_gmsh runs the check itself as well.
  if (checked)
    mortise::fuzz::expect_clean(
        [&] { (void)mortise::meshio::read_gmsh(scratch.write(data, size)); });
  return 0;
}
