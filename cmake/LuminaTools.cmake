# lumina_add_tool(NAME SOURCES src... [LIBS lib...]): one of tools/, linked with
# lumina_core (and LIBS), built with Lumina's warnings. As Embree's ADD_TUTORIAL.
function(lumina_add_tool name)
  cmake_parse_arguments(TOOL "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${TOOL_SOURCES})
  target_link_libraries(${name} PRIVATE lumina_core ${TOOL_LIBS})
  lumina_warnings(${name})
endfunction()
