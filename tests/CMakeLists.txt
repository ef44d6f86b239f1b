find_package(GTest REQUIRED)
add_executable(lumina_tests
  math/transform_test.cpp
  math/spawn_test.cpp
  util/cpu_test.cpp
  util/decimal_test.cpp
  util/memory_test.cpp
  accel/embree_accel_test.cpp
  accel/sphere_math_test.cpp
  accel/reference_accel_test.cpp
  check/cross_check_test.cpp
  check/stability_test.cpp
  render/optics_test.cpp
  render/integrator_test.cpp
  render/renderer_test.cpp
  render/sampler_test.cpp
  render/camera_test.cpp
  render/light_lanes_test.cpp
  render/frame_lanes_test.cpp
  render/texture_test.cpp
  render/emitters_test.cpp
  render/light_passes_test.cpp
  render/adaptive_test.cpp
  scene/scene_test.cpp
  scene/scene_json_test.cpp
  scene/obj_mesh_test.cpp
  scene/mtl_test.cpp
  scene/obj_parser_test.cpp
  scene/sandbox_test.cpp
  output/image_writer_test.cpp
  output/exr_deflate_test.cpp
  output/crop_merge_test.cpp
  output/cryptomatte_test.cpp
  output/compositing_exr_test.cpp
  output/preview_test.cpp
  output/film_test.cpp
  distributed/mpi_test.cpp
  app/cli_test.cpp
  app/faults_test.cpp
  scenes/figures_test.cpp
  scenes/far_coordinates_test.cpp
  fuzz/replay_test.cpp
)
target_include_directories(lumina_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
lumina_warnings(lumina_tests)
# OpenImageIO reads the outputs back: a reader independent of the OpenEXR writer.
target_link_libraries(lumina_tests PRIVATE lumina_core lumina_fuzz_targets OpenImageIO::OpenImageIO GTest::gtest GTest::gtest_main)
target_compile_definitions(lumina_tests PRIVATE
  LUMINA_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  LUMINA_BINARY="$<TARGET_FILE:lumina>")
if(lumina_with_mpi)
  target_compile_definitions(lumina_tests PRIVATE LUMINA_HAVE_MPI=1)
endif()
add_dependencies(lumina_tests lumina)
include(GoogleTest)
gtest_discover_tests(lumina_tests WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 60)

# Long runs: every scene 50 times in one process, peak memory flat and images identical.
add_test(NAME Soak.FiftyPassesKeepPeakMemoryFlatAndImagesIdentical
         COMMAND soak --passes 50 WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(Soak.FiftyPassesKeepPeakMemoryFlatAndImagesIdentical PROPERTIES LABELS soak TIMEOUT 600 RUN_SERIAL TRUE)

# `cmake --install` into a temporary prefix, a render from there, and `cpack -G DEB`.
add_test(NAME Install.RendersFromAPrefixAndPacksADebianPackage
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/install/install_test.sh ${PROJECT_BINARY_DIR})
set_tests_properties(Install.RendersFromAPrefixAndPacksADebianPackage PROPERTIES LABELS install TIMEOUT 300)
