# The warnings Lumina's own targets build with (not the third-party code they include).
# LUMINA_WERROR makes them errors: the release preset, which scripts/test.sh and so CI
# build, turns it on, so that the build stays warning-free.
option(LUMINA_WERROR "Treat warnings in Lumina's own targets as errors" OFF)
function(lumina_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wno-unused-parameter -Wformat=2)
  if(LUMINA_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()
