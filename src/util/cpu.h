#pragma once
// What the CPU (and the OS, which must save the wider registers) lets Lumina run beyond
// the x86-64 baseline the project is built for. Each answer is worked out once.

namespace lumina {

// F16C (half-float conversion) and the AVX state its VEX encoding needs.
bool cpuHasF16c();

// AVX-512 Foundation with the OS saving the opmask and ZMM registers. The 16-lane
// kernels that use it (render/light_lanes_avx512.cpp, accel/sphere_avx512.cpp) give
// the same bits as their SSE2 forms; on CPUs with a full-width divider (AMD Zen 4 and
// later, Intel's server cores) they run the divisions and square roots of 16 lanes in
// about the time SSE2 takes for 4.
bool cpuHasAvx512f();

// AVX2 with the OS saving the YMM registers: the 8-lane kernels of
// render/frame_lanes.cpp, which give the same bits as their scalar form.
bool cpuHasAvx2();

}  // namespace lumina
