// qemu_kernels_test.sh's control: executes AVX2 and FMA3 instructions unconditionally. Under qemu's
// `-cpu qemu64` it must die with SIGILL, or a dfc run under that CPU would prove nothing about
// AVX-free code; under `-cpu Haswell` it must print the right value, or the emulator does not
// emulate the CPU that the avx2 run claims to test.
#include <immintrin.h>

#include <cstdio>

int main(int argc, char**) {
  volatile float x = static_cast<float>(argc);  // 1 when run without arguments: not foldable
  const __m256 r = _mm256_fmadd_ps(_mm256_set1_ps(x), _mm256_set1_ps(2.0f), _mm256_set1_ps(3.0f));
  const __m256i i = _mm256_add_epi32(_mm256_cvtps_epi32(r), _mm256_set1_epi32(10));  // AVX2
  int out[8];
  _mm256_storeu_si256(reinterpret_cast<__m256i*>(out), i);
  std::printf("avx2 fma probe: %d\n", out[7]);  // 1 * 2 + 3 + 10
  return out[7] == 15 ? 0 : 1;
}
