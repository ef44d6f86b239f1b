#pragma once
// For a file of AVX-512 kernels only (functions marked [[gnu::target("avx512f")]], called
// where cpuHasAvx512f()): the intrinsics, with GCC 12's false warnings about them off for
// the rest of the file. Its AVX-512 intrinsics start from _mm512_undefined_*(), which
// -Wuninitialized and -Wmaybe-uninitialized report at every use (GCC bug 105593, fixed
// in GCC 13).
#if defined(__GNUC__) && !defined(__clang__) && __GNUC__ < 13
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <immintrin.h>
