// isa_check.sh's negative case: a function compiled with -mavx2 whose name names no kernel set,
// the way an inline function shared by a baseline file and a kernel file could leak. The check
// must reject this binary (ctest WILL_FAIL), or it could never fail.
#include <cstdio>

__attribute__((noinline)) void ScaleRow(float* x, int n, float s) {
  for (int i = 0; i < n; ++i) x[i] *= s;
}

int main() {
  float x[64];
  for (int i = 0; i < 64; ++i) x[i] = static_cast<float>(i);
  ScaleRow(x, 64, 2.0f);
  std::printf("%f\n", x[63]);
  return 0;
}
