# Installing like a tool: `cmake --install build --prefix P` puts the renderer and the
# tools a user runs in P/bin, the on-demand modules in P/lib/lumina (found relative to
# the executable, output/module_loader.h), the example scenes in P/share/lumina/scenes
# and the documentation in P/share/doc/lumina. `cpack -G DEB` (in the build folder)
# makes a Debian package whose dependencies dpkg-shlibdeps reads from the binaries.
include(GNUInstallDirs)

set(LUMINA_INSTALL_MODULE_DIR ${CMAKE_INSTALL_LIBDIR}/lumina)
file(RELATIVE_PATH lumina_bin_to_modules "/${CMAKE_INSTALL_BINDIR}" "/${LUMINA_INSTALL_MODULE_DIR}")
target_compile_definitions(lumina_core PRIVATE LUMINA_INSTALLED_MODULE_DIR="${lumina_bin_to_modules}")

# lumina_install(TOOLS target... MODULES target...)
function(lumina_install)
  cmake_parse_arguments(INSTALL "" "" "TOOLS;MODULES" ${ARGN})
  install(TARGETS ${INSTALL_TOOLS} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(TARGETS ${INSTALL_MODULES} LIBRARY DESTINATION ${LUMINA_INSTALL_MODULE_DIR})
  install(FILES ${PROJECT_SOURCE_DIR}/README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR})
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/scenes/ DESTINATION ${CMAKE_INSTALL_DATADIR}/lumina/scenes)
endfunction()

set(CPACK_PACKAGE_NAME lumina)
set(CPACK_PACKAGE_VENDOR "Lumina")
set(CPACK_PACKAGE_CONTACT "Lumina developers <lumina@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "Whitted ray tracer for OBJ scenes, writing HDR OpenEXR for compositing")
set(CPACK_PACKAGE_INSTALL_DIRECTORY lumina)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_PACKAGE_SECTION graphics)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
# The Depends line from the libraries the binaries and modules link (Embree, TBB,
# OpenEXR, libpng, OpenImageIO, OpenColorIO, OpenMPI, ...), as Debian's own packages do.
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_GENERATOR DEB)
include(CPack)
