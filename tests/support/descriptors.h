#pragma once
// The lowest free file descriptor (POSIX gives it to the next open): a reader that leaves a file
// open raises it. Tests of the readers compare it before and after.
#include <fcntl.h>
#include <unistd.h>

namespace mortise::fixtures {

inline int lowest_free_descriptor() {
  const int fd = ::open("/dev/null", O_RDONLY | O_CLOEXEC);
  if (fd >= 0) ::close(fd);
  return fd;
}

}  // namespace mortise::fixtures
