# libFuzzer targets (tools/fuzz builds and runs them). Clang only: the `fuzz` configure
# preset (CMakePresets.json) is the one configuration, `cmake --preset fuzz`.
# lumina_core (and, through it, everything linked in this tree) is compiled with the
# fuzzer's coverage instrumentation and AddressSanitizer + UndefinedBehaviorSanitizer;
# each target links libFuzzer's main. UBSan reports abort (no recovery), so libFuzzer
# counts them as crashes.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "LUMINA_FUZZ needs clang (libFuzzer), e.g. CC=clang-14 CXX=clang++-14")
endif()

# The sanitizer flags are cmake/LuminaSanitizers.cmake's, the sanitize preset's too.
target_compile_options(lumina_core PUBLIC -fsanitize=fuzzer-no-link ${LUMINA_SANITIZER_FLAGS})
# The command-line tool and the tools in this tree link lumina_core too: they need the
# sanitizer runtimes (not libFuzzer's main).
target_link_options(lumina_core INTERFACE ${LUMINA_SANITIZER_FLAGS})

# Debian ships tinyobjloader as an uninstrumented shared library; compiling its
# implementation here puts its parser under the sanitizers and the coverage map as
# well (the executable's definitions take precedence over the .so's).
add_library(lumina_fuzz_tinyobj OBJECT tinyobj_impl.cpp)
target_link_libraries(lumina_fuzz_tinyobj PRIVATE lumina_core)

foreach(target fuzz_scene_json fuzz_obj fuzz_mtl fuzz_render)
  add_executable(${target} ${target}.cpp $<TARGET_OBJECTS:lumina_fuzz_tinyobj>)
  target_link_libraries(${target} PRIVATE lumina_fuzz_targets)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
