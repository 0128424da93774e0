#include "mortise/meshio/descriptor_guard.h"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>

#include "support/mesh_fixtures.h"

namespace mortise::meshio {
namespace {

namespace fs = std::filesystem;

// A library that opens the file and gives up without closing it (libgmsh on a damaged .msh):
// the guard closes what was opened inside its scope, and only that.
TEST(DescriptorGuard, ClosesWhatWasLeftOpenInsideItsScope) {
  const fs::path path = fixtures::temp_dir() / "mesh.msh";
  std::ofstream(path) << "$MeshFormat\n";
  const int kept = ::open(path.c_str(), O_RDONLY);  // the caller's own, open before
  ASSERT_GE(kept, 0);
  int leaked = -1;
  std::FILE* lost = nullptr;
  {
    const DescriptorGuard guard(path);
    leaked = ::open(path.c_str(), O_RDONLY);
    lost = std::fopen(path.c_str(), "r");
    ASSERT_GE(leaked, 0);
    ASSERT_NE(lost, nullptr);
    EXPECT_EQ(DescriptorGuard::open_on(path).size(), 3u);
  }
  EXPECT_EQ(DescriptorGuard::open_on(path), std::vector<int>{kept});
  EXPECT_EQ(::fcntl(leaked, F_GETFD), -1);  // closed
  EXPECT_NE(::fcntl(kept, F_GETFD), -1);    // still open
  std::fclose(lost);  // frees the stream (its descriptor is gone: EBADF), as LeakSanitizer wants
  ::close(kept);
  EXPECT_TRUE(DescriptorGuard::open_on(path).empty());
  EXPECT_TRUE(DescriptorGuard::open_on(fixtures::temp_dir() / "absent.msh").empty());
}

}  // namespace
}  // namespace mortise::meshio
