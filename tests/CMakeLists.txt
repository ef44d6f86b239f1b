find_package(GTest REQUIRED)
add_executable(lumina_tests
  math/transform_test.cpp
)
target_link_libraries(lumina_tests PRIVATE lumina_core GTest::gtest GTest::gtest_main)
target_compile_definitions(lumina_tests PRIVATE
  LUMINA_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  LUMINA_BINARY="$<TARGET_FILE:lumina>")
include(GoogleTest)
gtest_discover_tests(lumina_tests WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 60)
