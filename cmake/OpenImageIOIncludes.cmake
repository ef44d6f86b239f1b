# Debian's OpenImageIO config lists /usr/include/opencv4 among its interface include
# directories even when OpenCV is not installed; CMake then refuses to configure.
# Keep only the include directories that exist on this machine.
foreach(prop INTERFACE_INCLUDE_DIRECTORIES INTERFACE_SYSTEM_INCLUDE_DIRECTORIES)
  get_target_property(oiio_dirs OpenImageIO::OpenImageIO ${prop})
  if(oiio_dirs)
    set(kept "")
    foreach(dir IN LISTS oiio_dirs)
      if(EXISTS "${dir}" OR dir MATCHES "^\\$<")
        list(APPEND kept "${dir}")
      endif()
    endforeach()
    set_target_properties(OpenImageIO::OpenImageIO PROPERTIES ${prop} "${kept}")
  endif()
endforeach()
