# The one definition of the sanitizer build: AddressSanitizer + UndefinedBehaviorSanitizer,
# every report fatal (no recovery), frame pointers kept for the stack traces. Used by the
# `sanitize` preset (LUMINA_SANITIZE=ON, scripts/test-sanitizers.sh) and by the fuzzers.
set(LUMINA_SANITIZER_FLAGS -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)

option(LUMINA_SANITIZE "Build everything with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
if(LUMINA_SANITIZE)
  add_compile_options(${LUMINA_SANITIZER_FLAGS})
  add_link_options(-fsanitize=address,undefined)
endif()
