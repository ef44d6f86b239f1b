# The warnings Lumina's own targets build with (not the third-party code they include).
function(lumina_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wno-unused-parameter -Wformat=2)
endfunction()
