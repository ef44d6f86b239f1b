cmake_minimum_required(VERSION 3.20)
project(lumina VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(LUMINA_BUILD_TESTS "Build the GoogleTest suite" ON)

find_package(embree 3.13 REQUIRED)
find_package(TBB REQUIRED)
find_package(OpenEXR 3 REQUIRED)
find_package(PNG REQUIRED)
find_package(OpenImageIO REQUIRED)  # only the lumina-oiio module and the tests link it
find_package(tinyobjloader REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(DEFLATE REQUIRED IMPORTED_TARGET libdeflate)  # the EXR zip blocks (output/exr_deflate.h)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(OpenImageIOIncludes)
include(LuminaWarnings)
include(LuminaSanitizers)
include(LuminaTools)

# Lumina never reads errno after maths; with it, every std::sqrt carries a branch to a
# libm call for negative input, which keeps the compiler from vectorizing the loops that
# normalize 16 rays at a time. Results are unchanged (sqrt stays correctly rounded).
add_compile_options(-fno-math-errno)
# No product is fused into an addition: the AVX-512 kernels (util/cpu.h) must give the
# SSE2 code's bits, and FMA is in every AVX-512 CPU. The baseline x86-64 build has no FMA,
# so this changes nothing there.
add_compile_options(-ffp-contract=off)

add_library(lumina_core STATIC
  src/util/error.cpp
  src/util/progress.cpp
  src/util/stats.cpp
  src/util/interrupt.cpp
  src/util/memory.cpp
  src/util/format.cpp
  src/util/cpu.cpp
  src/math/transform.cpp
  src/scene/scene.cpp
  src/scene/scene_json.cpp
  src/scene/obj_mesh.cpp
  src/scene/mtl.cpp
  src/scene/obj_parser.cpp
  src/scene/obj_builder.cpp
  src/scene/obj_tinyobj.cpp
  src/scene/bare_obj.cpp
  src/scene/load_scene.cpp
  src/scene/sandbox.cpp
  src/accel/intersector.cpp
  src/accel/embree_accel.cpp
  src/accel/sphere_avx512.cpp
  src/accel/reference_accel.cpp
  src/render/features.cpp
  src/render/renderer.cpp
  src/render/light_lanes_avx512.cpp
  src/render/frame_lanes_avx512.cpp
  src/render/frame_lanes.cpp
  src/render/camera_avx2.cpp
  src/render/camera_avx512.cpp
  src/render/sampler_avx2.cpp
  src/render/sampler_avx512.cpp
  src/render/light_lanes_avx2.cpp
  src/render/texture.cpp
  src/render/emitters.cpp
  src/render/face_normals.cpp
  src/render/memory_estimate.cpp
  src/check/cross_check.cpp
  src/check/image_compare.cpp
  src/check/stability.cpp
  src/check/stability_scenes.cpp
  src/check/stability_surfaces.cpp
  src/check/stability_scale.cpp
  src/check/stability_refraction.cpp
  src/output/film.cpp
  src/output/image_writer.cpp
  src/output/exr_file.cpp
  src/output/exr_deflate.cpp
  src/output/png_file.cpp
  src/output/module_loader.cpp
  src/output/oiio_module.cpp
  src/output/ocio_module.cpp
  src/output/atomic_file.cpp
  src/output/exr_merge.cpp
  src/output/cryptomatte.cpp
)
target_include_directories(lumina_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
lumina_warnings(lumina_core)
target_link_libraries(lumina_core PUBLIC
  embree TBB::tbb OpenEXR::OpenEXR OpenEXR::OpenEXRCore PkgConfig::DEFLATE PNG::PNG tinyobjloader::tinyobjloader
  nlohmann_json::nlohmann_json Threads::Threads ${CMAKE_DL_LIBS})
# Where the modules are looked for last, by executables inside the build folder (the
# tests and tools in its subfolders): the build folder.
target_compile_definitions(lumina_core PRIVATE LUMINA_BUILD_DIR="${CMAKE_BINARY_DIR}"
  PUBLIC LUMINA_VERSION="${PROJECT_VERSION}")
include(LuminaInstall)

# OpenImageIO in a module of its own, opened only by runs that need it (output/oiio_module.h).
lumina_add_module(lumina_oiio lumina-oiio src/output/oiio_plugin.cpp LIBS OpenImageIO::OpenImageIO)

# OpenColorIO, for the preview's view transforms, in a module of its own as well
# (output/ocio_module.h). Optional: without it, --view and --ocio-config are refused.
pkg_check_modules(OCIO QUIET IMPORTED_TARGET OpenColorIO)
if(OCIO_FOUND)
  lumina_add_module(lumina_ocio lumina-ocio src/output/ocio_plugin.cpp LIBS PkgConfig::OCIO)
else()
  message(STATUS "OpenColorIO not found: previews without view transforms (apt-get install libopencolorio-dev)")
endif()

# MPI (Debian's OpenMPI) is optional: with it, the same binary renders alone or as one
# rank of an mpirun job; without it, mpirun jobs are refused with a message.
set(MPI_CXX_SKIP_MPICXX ON)  # the C API only; the C++ bindings are deprecated
find_package(MPI COMPONENTS CXX QUIET)
option(LUMINA_MPI "Distributed rendering through MPI, when MPI is found" ON)
set(lumina_with_mpi OFF)
if(LUMINA_MPI AND MPI_CXX_FOUND)
  set(lumina_with_mpi ON)
elseif(LUMINA_MPI)
  message(STATUS "MPI not found: building without distributed rendering (apt-get install libopenmpi-dev)")
endif()
if(lumina_with_mpi)
  set(lumina_cluster src/distributed/cluster_mpi.cpp)
else()
  set(lumina_cluster src/distributed/cluster_single.cpp)
endif()

add_executable(lumina
  ${lumina_cluster}
  src/app/main.cpp
  src/app/cmd_render.cpp
  src/app/render_args.cpp
  src/app/render_outputs.cpp
  src/app/render_summary.cpp
  src/app/cmd_info.cpp
  src/app/cmd_check.cpp
  src/app/cmd_merge.cpp
  src/app/common.cpp
)
target_link_libraries(lumina PRIVATE lumina_core CLI11::CLI11)
lumina_warnings(lumina)
add_dependencies(lumina lumina_oiio)
if(OCIO_FOUND)
  add_dependencies(lumina lumina_ocio)
endif()
if(lumina_with_mpi)
  target_link_libraries(lumina PRIVATE MPI::MPI_CXX)
endif()

# The fuzz targets' bodies (fuzz/fuzz_targets.h): a library that both the libFuzzer
# entry points (fuzz/) and the replay test (tests/fuzz/) link.
if(LUMINA_BUILD_TESTS OR LUMINA_FUZZ)
  add_library(lumina_fuzz_targets STATIC fuzz/fuzz_targets.cpp)
  target_include_directories(lumina_fuzz_targets PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/fuzz)
  target_link_libraries(lumina_fuzz_targets PUBLIC lumina_core)
  lumina_warnings(lumina_fuzz_targets)
endif()

if(LUMINA_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

option(LUMINA_FUZZ "Build the libFuzzer targets (clang only)" OFF)
if(LUMINA_FUZZ)
  add_subdirectory(fuzz)
endif()

# The start-up floor (docs/benchmarks.md): Embree, TBB and OpenEXR, nothing else.
add_executable(startup-floor tools/startup_floor.cpp)
target_link_libraries(startup-floor PRIVATE embree TBB::tbb OpenEXR::OpenEXR)
lumina_warnings(startup-floor)

lumina_add_tool(stability-report SOURCES tools/stability_report.cpp)

lumina_add_tool(make-large-scene SOURCES tools/make_large_scene.cpp)

lumina_add_tool(bench SOURCES tools/bench.cpp)

lumina_add_tool(speed-vs-error SOURCES tools/speed_vs_error.cpp)

lumina_add_tool(bench-mpi SOURCES tools/bench_mpi.cpp)

lumina_add_tool(exr-compose SOURCES tools/exr_compose.cpp)

lumina_add_tool(soak SOURCES tools/soak.cpp)

# What `cmake --install` and `cpack` ship (cmake/LuminaInstall.cmake): the renderer, the
# tools a user runs, the modules it opens on demand.
set(lumina_modules lumina_oiio)
if(OCIO_FOUND)
  list(APPEND lumina_modules lumina_ocio)
endif()
lumina_install(TOOLS lumina exr-compose stability-report speed-vs-error MODULES ${lumina_modules})
