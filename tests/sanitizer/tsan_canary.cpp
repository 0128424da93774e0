// A deliberate data race in an OpenMP loop (make tsan only): the ThreadSanitizer set-up
// (clang, libomp, Archer, ignore_noninstrumented_modules) must report it, so that a passing
// ThreadSanitizer run means something. Registered with WILL_FAIL.
#include <cstdio>

int main() {
  double sum = 0;
#pragma omp parallel for
  for (int i = 0; i < 100000; ++i) sum += i;  // the race
  std::printf("sum %g\n", sum);
  return 0;
}
