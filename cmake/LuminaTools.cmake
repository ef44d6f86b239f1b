# lumina_add_tool(NAME SOURCES src... [LIBS lib...]): one of tools/, linked with
# lumina_core and CLI11 (every tool parses its command line with it) and LIBS, built with Lumina's warnings. As Embree's ADD_TUTORIAL.
function(lumina_add_tool name)
  cmake_parse_arguments(TOOL "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${TOOL_SOURCES})
  target_link_libraries(${name} PRIVATE lumina_core CLI11::CLI11 ${TOOL_LIBS})
  lumina_warnings(${name})
endfunction()

# lumina_add_module(TARGET FILE_NAME SOURCE LIBS lib...): an on-demand module
# (output/module_loader.h), built beside the executable as FILE_NAME.so, exporting only
# its table.
function(lumina_add_module target file source)
  cmake_parse_arguments(MODULE "" "" "LIBS" ${ARGN})
  add_library(${target} MODULE ${source})
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(${target} PRIVATE ${MODULE_LIBS})
  lumina_warnings(${target})
  set_target_properties(${target} PROPERTIES PREFIX "" OUTPUT_NAME ${file}
    LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR} CXX_VISIBILITY_PRESET hidden)
endfunction()
